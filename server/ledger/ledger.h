// The SQLite sales ledger: the system of record of every checkout, item and failure.
#ifndef CHECKOUT_SERVER_LEDGER_LEDGER_H_
#define CHECKOUT_SERVER_LEDGER_LEDGER_H_

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ledger/sqlite.h"

namespace checkout::ledger {

/// One step of a checkout. seq counts 1, 2, ... within the checkout; gseq orders
/// all events of the ledger (lane-wide streams resume from it).
struct Event {
  int64_t gseq = 0;
  std::string checkout_id;
  std::string lane;
  int64_t seq = 0;
  std::string at;  ///< ISO 8601 UTC, millisecond precision
  std::string type;
  nlohmann::json payload;
};

struct LineItemInput {
  std::string gtin14;       ///< 14 digits, check digit verified by the caller
  std::string symbology;
  std::string raw_text;
  std::optional<std::string> name;        ///< from the catalogue when known
  std::optional<int64_t> price_cents;     ///< from the catalogue when known
  std::optional<int64_t> voids_line;      ///< set for a void row
  nlohmann::json details = nlohmann::json::object();  ///< extra fields for the event
};

struct LineItem {
  std::string checkout_id;
  std::string lane;
  std::string currency;
  int64_t line_no = 0;
  int64_t event_seq = 0;
  std::string gtin14, symbology, raw_text;
  std::optional<std::string> name;
  std::optional<int64_t> price_cents;
  std::optional<int64_t> voids_line;
  std::string at;
};

struct Failure {
  std::string checkout_id;
  std::string lane;
  int64_t event_seq = 0;
  std::string kind;  ///< missed, slipped, two_items, collision, no_grasp, barcode_not_found, ...
  std::string message;
  bool needs_attention = false;
  std::string at;
};

struct Product {
  std::string gtin14;
  std::string name;
  int64_t price_cents = 0;
  std::string currency;
  /// The outer pack's three sides (mm, any order), when the catalogue gives them.
  std::optional<std::array<int64_t, 3>> pack_mm;
};

/// The checkout resource as the ledger knows it; state derives from its events.
struct CheckoutSummary {
  std::string id, lane, created_at, currency, state, state_at;
  std::string started_by;  ///< the token that started it; "" before schema 2
  std::string reason;  ///< the latest state event's reason (why needs_attention / aborted)
  nlohmann::json request;
  int64_t item_count = 0;     ///< line items minus voids
  int64_t total_cents = 0;    ///< sum of known prices, voids subtracted
  int64_t unpriced_items = 0; ///< items the catalogue did not know
  int64_t last_seq = 0;
};

/// An image a checkout step wrote (grasp overlay, barcode crop), named by its event.
struct ArtifactRef {
  int64_t event_seq = 0;
  std::string event_type;  ///< grasp.planned, scan.view, ...
  std::string name;        ///< file name inside the checkout's artifact folder
};

/// Everything a client sees of one checkout, read as one snapshot.
struct CheckoutDetail {
  CheckoutSummary summary;
  std::vector<LineItem> items;     ///< by line number, voids included
  std::vector<Failure> failures;   ///< in order
  std::vector<ArtifactRef> artifacts;
  std::string updated_at;          ///< time of the newest event of any kind
};

/// How SQLite runs one of the ledger's reads (EXPLAIN QUERY PLAN, one line per step).
struct ReadPlan {
  std::string name;  ///< e.g. "items of a checkout"
  std::string sql;
  std::vector<std::string> plan;
};

struct CheckoutFilter {
  std::optional<std::string> lane, state, since, until;  ///< since/until: ISO 8601 prefixes
  int64_t limit = 100;
};

struct TimeFilter {
  std::optional<std::string> since, until, lane, checkout_id;
  int64_t limit = 1000;
};

struct DayTotal {
  std::string day;  ///< YYYY-MM-DD (UTC)
  std::string lane;
  std::string currency;
  int64_t checkouts = 0, items = 0, total_cents = 0;
};

struct IdempotencyRecord {
  std::string request_hash;
  std::string checkout_id;
};

/// What Ledger::health() knows; cheap to ask (see there).
struct LedgerHealth {
  bool readable = false;      ///< a read connection answers
  bool integrity_ok = false;  ///< the newest PRAGMA quick_check said "ok"
  bool writable = true;       ///< false from a failed write until a write succeeds
  std::string message;        ///< "ok", or what is wrong (SQLite's words)
};

/// Thread-safe. One writer connection used under a mutex with BEGIN IMMEDIATE (the
/// ledger has one writer by design), and read connections per caller so queries do
/// not wait for writes (WAL). Every append returns only after COMMIT with
/// synchronous=FULL: an acknowledged write survives a crash of the process or the
/// machine.
class Ledger {
 public:
  /// Opens (creating if needed) and migrates `file` to the built-in schema.
  /// @throws LedgerError if the file is unusable or newer than this binary.
  explicit Ledger(const std::filesystem::path& file);
  ~Ledger();

  const std::filesystem::path& file() const { return file_; }
  int schema_version() const { return schema_version_; }
  /// Readable, the last quick_check ok, and no write failing. Cheap: quick_check
  /// reads the whole file (0.8 s on 520 MB), so it runs at most once per
  /// `quick_check_interval` and never twice at once; probes get the cached verdict.
  LedgerHealth health();
  /// health() is readable and integrity_ok.
  bool healthy();
  /// Default 10 minutes; tests shorten it.
  void set_quick_check_interval(std::chrono::milliseconds interval);
  /// Moves after every committed write of this Ledger (which is the ledger file's
  /// only writer by design), never otherwise: readers that saw one value may reuse
  /// what they read while it stays. Lock-free.
  uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

  /// How many quick_checks ran (for tests and metrics).
  int64_t quick_checks_run() const { return quick_checks_run_.load(); }

  // ---- writes (each one transaction) ----

  /// New checkout with event 1 = {"type":"checkout.state","payload":{"state":"accepted"}}, and
  /// the idempotency key when given. Returns the new id.
  /// The key is scoped to `principal` (the token's name), who is recorded as the
  /// starter. @throws LedgerError if the key already exists (caller checks first).
  std::string create_checkout(const std::string& lane, const nlohmann::json& request,
                              const std::string& currency,
                              const std::optional<std::string>& idempotency_key,
                              const std::string& request_hash, const std::string& principal = "");
  /// Appends one event with the next seq. Text that is not valid UTF-8 (a plugin's
  /// truncated multibyte string, Latin-1) is stored with U+FFFD in its place, and a
  /// value that is not JSON (a report that did not parse) as null: what a plugin
  /// says never fails the write. @throws LedgerError for an unknown or finished
  /// checkout, or when the file cannot be written.
  Event append_event(const std::string& checkout_id, const std::string& type,
                     const nlohmann::json& payload);
  /// Event "item.added" ("item.voided" for a void; payload: the line) plus the line_items row, atomically.
  Event append_line_item(const std::string& checkout_id, const LineItemInput& item);
  /// Event "failure.recorded" plus the failures row, atomically.
  Event append_failure(const std::string& checkout_id, const std::string& kind,
                       const std::string& message, bool needs_attention,
                       const nlohmann::json& details = nlohmann::json::object());
  /// Inserts or updates catalogue rows; returns how many. Accepts a JSON array, or
  /// an object with an "items" array, of {gtin|gtin14, name|display_name, price_cents[,
  /// currency][, pack_mm: three sides in mm]}.
  /// @throws LedgerError naming the file and the entry that is wrong.
  int seed_catalogue(const std::filesystem::path& file, const std::string& default_currency);
  void upsert_product(const Product& p);

  // ---- reads ----

  /// The key as `principal` used it; a key stored before keys were per token
  /// (principal "") matches any principal.
  std::optional<IdempotencyRecord> find_idempotency_key(const std::string& principal, const std::string& key);
  std::optional<CheckoutSummary> checkout(const std::string& id);
  /// The checkout with its items, failures and artifacts from one read transaction,
  /// so the state, the total and the items are of the same moment (separate reads
  /// during a running checkout could show an item without its total).
  /// @throws LedgerError when the file cannot be read.
  std::optional<CheckoutDetail> checkout_detail(const std::string& id);
  std::vector<CheckoutSummary> checkouts(const CheckoutFilter& f);
  /// Checkouts whose state is not terminal (completed, canceled, aborted).
  std::vector<CheckoutSummary> unfinished_checkouts();
  std::vector<Event> events(const std::string& checkout_id, int64_t after_seq, int64_t limit = 1000);
  /// Events of every checkout of `lane` with gseq > after_gseq.
  std::vector<Event> lane_events(const std::string& lane, int64_t after_gseq, int64_t limit = 1000);
  std::vector<LineItem> line_items(const std::string& checkout_id);
  std::vector<LineItem> line_items(const TimeFilter& f);
  std::vector<Failure> failures(const std::string& checkout_id);
  std::vector<Failure> failures(const TimeFilter& f);
  /// Per day (UTC), lane and currency, newest day first.
  std::vector<DayTotal> totals_by_day(const TimeFilter& f);
  std::optional<Product> product(const std::string& gtin14);
  /// The query plans of the reads the API serves most, for tests and for an
  /// operator who wonders why a ledger got slow: each should search an index.
  std::vector<ReadPlan> explain_reads();

 private:
  class ReadLease;
  ReadLease read();
  /// Runs `f` under the write mutex, noting whether the storage failed.
  template <class F>
  auto write(F&& f) -> decltype(f());
  Event insert_event(const std::string& checkout_id, const std::string& type,
                     const nlohmann::json& payload);

  std::filesystem::path file_;
  int schema_version_ = 0;
  std::mutex write_mu_;
  std::unique_ptr<Connection> writer_;
  std::mutex pool_mu_;
  std::vector<std::unique_ptr<Connection>> readers_;

  mutable std::mutex health_mu_;
  std::string write_error_;  // empty: the last write succeeded
  std::optional<std::chrono::steady_clock::time_point> checked_at_;
  bool integrity_ok_ = false;
  std::string integrity_message_;
  std::chrono::milliseconds quick_check_interval_{std::chrono::minutes(10)};
  std::mutex check_mu_;  // one quick_check at a time
  std::atomic<int64_t> quick_checks_run_{0};
  std::atomic<uint64_t> generation_{1};
};

/// `text` with every byte sequence that is not UTF-8 replaced by U+FFFD.
std::string valid_utf8(std::string_view text);

/// True for completed, canceled, aborted.
bool is_terminal_state(const std::string& state);

}  // namespace checkout::ledger

#endif  // CHECKOUT_SERVER_LEDGER_LEDGER_H_
