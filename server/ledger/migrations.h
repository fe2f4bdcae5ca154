// Numbered schema migrations (schema/NNNN_name.sql), tracked in PRAGMA user_version.
#ifndef CHECKOUT_SERVER_LEDGER_MIGRATIONS_H_
#define CHECKOUT_SERVER_LEDGER_MIGRATIONS_H_

#include <span>
#include <string>
#include <vector>

#include "ledger/sqlite.h"

namespace checkout::ledger {

struct Migration {
  int version;       ///< NNNN of the file name; versions are 1, 2, 3, ... without gaps
  std::string name;  ///< file name, for messages
  std::string sql;
};

/// The migrations of schema/, compiled into the binary so that an installed
/// checkoutd never depends on the source tree.
const std::vector<Migration>& builtin_migrations();

/// Brings the database up to the last migration's version, applying each missing
/// one in its own BEGIN IMMEDIATE transaction together with its user_version bump,
/// so a crash leaves the ledger at a whole version. Returns the final version.
/// @throws LedgerError if the file's user_version is newer than the newest migration
///   (a ledger written by a newer checkoutd), or if a migration fails (that
///   migration is rolled back; earlier ones stay).
int migrate(Connection& db, std::span<const Migration> migrations);

}  // namespace checkout::ledger

#endif  // CHECKOUT_SERVER_LEDGER_MIGRATIONS_H_
