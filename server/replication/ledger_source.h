// The store side of shipping: reads the SQLite ledger's events after a gseq, with
// the rows derived from them, on its own read-only connection.
#ifndef CHECKOUT_SERVER_REPLICATION_LEDGER_SOURCE_H_
#define CHECKOUT_SERVER_REPLICATION_LEDGER_SOURCE_H_

#include <cstdint>
#include <filesystem>
#include <string>

#include "ledger/sqlite.h"

namespace checkout::replication {

/// One batch: the events with lo < gseq <= hi and the checkouts, line_items and
/// failures rows they made, each table as a JSON array text (the central side
/// reads them with json_to_recordset, one statement per table).
struct Batch {
  int64_t lo = 0, hi = 0;  ///< gseq range (lo, hi]
  int64_t events = 0;      ///< number of events in the range
  std::string last_event_at;
  std::string events_json = "[]", checkouts_json = "[]", line_items_json = "[]",
              failures_json = "[]";
};

/// Not thread-safe: one owner (the shipper thread, or a tool).
class LedgerSource {
 public:
  /// Opens `ledger` read-only. A reader never blocks the store's writer (WAL), and
  /// every read here is one short statement, so checkpoints are not held back.
  /// @throws ledger::LedgerError when the file cannot be opened.
  explicit LedgerSource(const std::filesystem::path& ledger);

  /// The newest gseq, 0 for an empty ledger.
  int64_t max_gseq();
  /// The time (ISO 8601) of the event `gseq`, "" when there is none.
  std::string event_at(int64_t gseq);
  /// Up to `limit` events after `after_gseq`, in gseq order, with their rows.
  /// @pre limit >= 1.
  Batch read(int64_t after_gseq, int64_t limit);

  ledger::Connection& connection() { return db_; }

 private:
  ledger::Connection db_;
};

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_LEDGER_SOURCE_H_
