// What head office asks of the central database, and the check that a store's
// SQLite ledger and its central copy agree. Used by checkout-chain and tests.
#ifndef CHECKOUT_SERVER_REPLICATION_CHAIN_QUERIES_H_
#define CHECKOUT_SERVER_REPLICATION_CHAIN_QUERIES_H_

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "replication/pg.h"

namespace checkout::replication {

struct StoreDayTotal {
  std::string store_id, day, currency;  ///< day: YYYY-MM-DD (UTC)
  int64_t checkouts = 0, items = 0, total_cents = 0, unpriced_items = 0;
};

struct TotalsFilter {
  std::optional<std::string> store_id, since, until;  ///< since/until: YYYY-MM-DD, until exclusive
};

/// Rows of the sales_by_store_day view, by store then day.
std::vector<StoreDayTotal> totals_by_store_day(PgConnection& db, const TotalsFilter& f);

struct TableCounts {
  int64_t events = 0, checkouts = 0, line_items = 0, failures = 0;
  bool operator==(const TableCounts&) const = default;
};

struct VerifyReport {
  std::string store_id;
  int64_t central_gseq = 0;  ///< the cursor: the compared range is gseq 1..central_gseq
  int64_t local_gseq = 0;    ///< newest event of the store's ledger (the rest is lag)
  TableCounts local, central;
  std::string local_hash, central_hash;  ///< SHA-256 over the events of the range, hex
  std::vector<std::string> problems;     ///< empty when the copies agree
  bool agree() const { return problems.empty(); }
  nlohmann::json to_json() const;
};

/// Compares the store's SQLite ledger `ledger` (opened read-only) with its
/// central copy, up to the store's central cursor: counts of every table and a
/// SHA-256 over the events in gseq order (gseq, checkout, lane, seq, time, type,
/// canonical payload), so a missing, doubled, reordered or altered event shows.
/// @throws PgError, ledger::LedgerError.
VerifyReport verify_store(PgConnection& db, const std::string& store_id,
                          const std::filesystem::path& ledger);

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_CHAIN_QUERIES_H_
