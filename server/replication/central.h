// The central side of shipping: the PostgreSQL schema's migrations, a store's
// cursor, and writing one batch as one transaction.
#ifndef CHECKOUT_SERVER_REPLICATION_CENTRAL_H_
#define CHECKOUT_SERVER_REPLICATION_CENTRAL_H_

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "replication/ledger_source.h"
#include "replication/pg.h"

namespace checkout::replication {

struct CentralMigration {
  int version;       ///< NNNN of the file name
  std::string name;  ///< file name, for messages
  std::string sql;
};

/// The migrations of schema/central/, compiled in.
const std::vector<CentralMigration>& central_migrations();

/// Applies the missing migrations, each in its own transaction together with its
/// row in central_schema_migrations, under an advisory lock so that stores
/// starting together migrate once. Returns the final version.
/// @throws PgError (a failed migration is rolled back), or std::runtime_error when
///   the database is newer than this binary.
int migrate_central(PgConnection& db);

/// The applied version, 0 for an empty database.
int central_version(PgConnection& db);

/// The cursor is not where this shipper left it: another process ships with the
/// same store id. Nothing of the batch was written.
class CursorMoved : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StoreCursor {
  std::string store_id;
  int64_t last_gseq = 0;
  std::string last_event_at;  ///< ISO 8601 UTC, "" before the first batch
  int64_t batches = 0;
  std::string updated_at;
  double seconds_since_update = 0;
};

/// Creates the store's cursor at 0 if it has none; returns its last_gseq.
/// @throws PgError (e.g. a store id the schema's CHECK refuses).
int64_t open_store(PgConnection& db, const std::string& store_id);

/// The store's cursor, std::nullopt for a store that never shipped.
std::optional<StoreCursor> store_cursor(PgConnection& db, const std::string& store_id);
std::vector<StoreCursor> store_cursors(PgConnection& db);

/// Writes `b`'s rows and moves the store's cursor from b.lo to b.hi, in one
/// transaction. @pre b.hi > b.lo.
/// @throws CursorMoved when the cursor is not at b.lo; PgError otherwise (a lost
///   link or a refused row: nothing was written, or, if COMMIT's answer was lost,
///   everything was, which the next open_store shows).
void write_batch(PgConnection& db, const std::string& store_id, const Batch& b);

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_CENTRAL_H_
