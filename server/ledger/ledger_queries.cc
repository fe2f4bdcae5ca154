// The ledger's reads: the read connections, health, and every query. The
// writes are in ledger.cc.
#include "ledger/ledger.h"

namespace checkout::ledger {
namespace {

using nlohmann::json;

constexpr const char* kSummarySelect = R"sql(
  SELECT c.id, c.lane, c.created_at, c.currency, c.request_json, s.state, s.state_at, c.started_by,
    (SELECT count(*) FILTER (WHERE voids_line IS NULL) - count(*) FILTER (WHERE voids_line IS NOT NULL)
       FROM line_items li WHERE li.checkout_id = c.id),
    (SELECT coalesce(sum(CASE WHEN voids_line IS NULL THEN price_cents ELSE -price_cents END), 0)
       FROM line_items li WHERE li.checkout_id = c.id),
    (SELECT count(*) FROM line_items li WHERE li.checkout_id = c.id AND price_cents IS NULL
       AND voids_line IS NULL),
    (SELECT max(seq) FROM events e WHERE e.checkout_id = c.id), s.reason
  FROM checkouts c CROSS JOIN checkout_states s ON s.checkout_id = c.id
)sql";
// CROSS JOIN keeps checkouts as the outer loop (SQLite's documented way to fix a
// join order): filtered by id, lane or time through its own indexes, then the
// state of each one found. Left to itself, without statistics, SQLite would walk
// every state event of the ledger to find one lane's checkouts.

CheckoutSummary summary_from(const Statement& s) {
  CheckoutSummary c;
  c.id = s.text(0);
  c.lane = s.text(1);
  c.created_at = s.text(2);
  c.currency = s.text(3);
  c.request = json::parse(s.text(4));
  c.state = s.text(5);
  c.state_at = s.text(6);
  c.started_by = s.text(7);
  c.item_count = s.int64(8);
  c.total_cents = s.int64(9);
  c.unpriced_items = s.int64(10);
  c.last_seq = s.int64(11);
  c.reason = s.text(12);
  return c;
}

constexpr const char* kEventSelect =
    "SELECT e.gseq, e.checkout_id, c.lane, e.seq, e.at, e.type, e.payload FROM events e "
    "JOIN checkouts c ON c.id = e.checkout_id ";

Event event_from(const Statement& s) {
  return Event{s.int64(0), s.text(1), s.text(2), s.int64(3), s.text(4), s.text(5), json::parse(s.text(6))};
}

constexpr const char* kItemSelect =
    "SELECT li.checkout_id, c.lane, c.currency, li.line_no, li.event_seq, li.gtin14, li.symbology, li.raw_text, "
    "li.name, li.price_cents, li.voids_line, li.at FROM line_items li JOIN checkouts c ON c.id = li.checkout_id ";

LineItem item_from(const Statement& s) {
  return LineItem{s.text(0), s.text(1), s.text(2), s.int64(3), s.int64(4), s.text(5), s.text(6), s.text(7),
                  s.opt_text(8), s.opt_int64(9), s.opt_int64(10), s.text(11)};
}

constexpr const char* kFailureSelect =
    "SELECT f.checkout_id, c.lane, f.event_seq, f.kind, f.message, f.needs_attention, f.at FROM failures f "
    "JOIN checkouts c ON c.id = f.checkout_id ";

Failure failure_from(const Statement& s) {
  return Failure{s.text(0), s.text(1), s.int64(2), s.text(3), s.text(4), s.int64(5) != 0, s.text(6)};
}

// The reads of one checkout, named for explain_reads().
const std::string kCheckoutById = std::string(kSummarySelect) + " WHERE c.id = ?";
const std::string kItemsOfCheckout = std::string(kItemSelect) + "WHERE li.checkout_id = ? ORDER BY li.line_no";
const std::string kFailuresOfCheckout = std::string(kFailureSelect) + "WHERE f.checkout_id = ? ORDER BY f.id";
const std::string kEventsOfCheckout =
    std::string(kEventSelect) + "WHERE e.checkout_id = ? AND e.seq > ? ORDER BY e.seq LIMIT ?";
constexpr const char* kArtifactsOfCheckout =
    "SELECT seq, type, json_extract(payload, '$.artifact') FROM events "
    "WHERE checkout_id = ? AND json_type(payload, '$.artifact') = 'text' ORDER BY seq";
constexpr const char* kNewestEventOfCheckout = "SELECT at FROM events WHERE checkout_id = ? ORDER BY seq DESC LIMIT 1";
// Ledger lists, newest first. By time rather than by id: the time index then
// gives both the range of a since/until filter and the order, so a query for
// today's few items never walks the whole table to find that there are no more.
std::string items_sql(const std::string& where) {
  return std::string(kItemSelect) + where + " ORDER BY li.at DESC, li.id DESC LIMIT ?";
}
std::string failures_sql(const std::string& where) {
  return std::string(kFailureSelect) + where + " ORDER BY f.at DESC, f.id DESC LIMIT ?";
}
const std::string kCheckoutsOfLane =
    std::string(kSummarySelect) + " WHERE c.lane = ? ORDER BY c.created_at DESC, c.id DESC LIMIT ?";

// Appends "AND <col> <op> ?" for each present filter value; binds in order later.
struct Where {
  std::string sql;
  std::vector<std::string> args;
  void add(const std::optional<std::string>& v, const std::string& clause) {
    if (!v) return;
    sql += (sql.empty() ? " WHERE " : " AND ") + clause;
    args.push_back(*v);
  }
  void bind(Statement& s) const {
    for (size_t i = 0; i < args.size(); ++i) s.bind(static_cast<int>(i + 1), std::string_view(args[i]));
  }
};

}  // namespace

class Ledger::ReadLease {
 public:
  ReadLease(Ledger& l, std::unique_ptr<Connection> c) : l_(l), c_(std::move(c)) {}
  ReadLease(ReadLease&&) = default;
  ~ReadLease() {
    if (!c_) return;
    std::lock_guard lock(l_.pool_mu_);
    l_.readers_.push_back(std::move(c_));
  }
  Connection* operator->() { return c_.get(); }
  Connection& operator*() { return *c_; }

 private:
  Ledger& l_;
  std::unique_ptr<Connection> c_;
};

Ledger::ReadLease Ledger::read() {
  {
    std::lock_guard lock(pool_mu_);
    if (!readers_.empty()) {
      auto c = std::move(readers_.back());
      readers_.pop_back();
      return ReadLease(*this, std::move(c));
    }
  }
  return ReadLease(*this, std::make_unique<Connection>(file_, true));
}

void Ledger::set_quick_check_interval(std::chrono::milliseconds interval) {
  std::lock_guard h(health_mu_);
  quick_check_interval_ = interval;
}

LedgerHealth Ledger::health() {
  LedgerHealth out;
  try {
    auto r = read();
    auto s = r->prepare("SELECT count(*) FROM sqlite_schema");
    out.readable = s.step();
  } catch (const LedgerError& e) {
    out.message = std::string("cannot read: ") + e.what();
  }
  if (out.readable) {
    const auto now = std::chrono::steady_clock::now();
    bool never, due;
    {
      std::lock_guard h(health_mu_);
      never = !checked_at_;
      due = never || now - *checked_at_ >= quick_check_interval_;
    }
    // The first verdict is waited for; later ones are refreshed by one caller
    // while the others answer with the cached one.
    std::unique_lock check(check_mu_, std::defer_lock);
    if (never) check.lock();
    else if (due) check.try_lock();
    bool run = false;
    if (check.owns_lock()) {
      std::lock_guard h(health_mu_);
      run = !checked_at_ || now - *checked_at_ >= quick_check_interval_;
    }
    if (run) {
      // Not under health_mu_: writers note their outcome there meanwhile.
      bool ok = false;
      std::string message;
      try {
        auto r = read();
        auto s = r->prepare("PRAGMA quick_check");
        ok = s.step() && s.text(0) == "ok";
        message = ok ? "ok" : "quick_check failed: " + s.text(0);
      } catch (const LedgerError& e) {
        message = std::string("quick_check failed: ") + e.what();
      }
      ++quick_checks_run_;
      std::lock_guard h(health_mu_);
      checked_at_ = now;
      integrity_ok_ = ok;
      integrity_message_ = message;
    }
    std::lock_guard h(health_mu_);
    out.integrity_ok = integrity_ok_;
    out.writable = write_error_.empty();
    if (!out.integrity_ok) out.message = integrity_message_ + " (" + file_.string() + ")";
    else if (!out.writable) out.message = "writes fail: " + write_error_;
    else out.message = "ok";
  }
  return out;
}

bool Ledger::healthy() {
  const LedgerHealth h = health();
  return h.readable && h.integrity_ok;
}

std::optional<IdempotencyRecord> Ledger::find_idempotency_key(const std::string& principal, const std::string& key) {
  auto r = read();
  // The principal's own key first, then a global one from before schema 2.
  auto s = r->prepare("SELECT request_hash, checkout_id FROM idempotency_keys WHERE key = ? AND principal IN (?, '') "
                      "ORDER BY principal = '' LIMIT 1");
  s.bind(1, std::string_view(key)).bind(2, std::string_view(principal));
  if (!s.step()) return std::nullopt;
  return IdempotencyRecord{s.text(0), s.text(1)};
}

std::optional<CheckoutSummary> Ledger::checkout(const std::string& id) {
  auto r = read();
  auto s = r->prepare(kCheckoutById);
  s.bind(1, std::string_view(id));
  if (!s.step()) return std::nullopt;
  return summary_from(s);
}

namespace {
// BEGIN ... COMMIT on a read connection: every statement inside sees one snapshot.
class ReadSnapshot {
 public:
  explicit ReadSnapshot(Connection& c) : c_(c) { c_.exec("BEGIN"); }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;
  ~ReadSnapshot() {
    try {
      c_.exec("COMMIT");
    } catch (...) {
      // A read transaction has nothing to lose; the next BEGIN starts afresh.
    }
  }

 private:
  Connection& c_;
};
}  // namespace

std::optional<CheckoutDetail> Ledger::checkout_detail(const std::string& id) {
  auto r = read();
  ReadSnapshot snapshot(*r);
  CheckoutDetail d;
  {
    auto s = r->prepare(kCheckoutById);
    s.bind(1, std::string_view(id));
    if (!s.step()) return std::nullopt;
    d.summary = summary_from(s);
  }
  {
    auto s = r->prepare(kItemsOfCheckout);
    s.bind(1, std::string_view(id));
    while (s.step()) d.items.push_back(item_from(s));
  }
  {
    auto s = r->prepare(kFailuresOfCheckout);
    s.bind(1, std::string_view(id));
    while (s.step()) d.failures.push_back(failure_from(s));
  }
  {
    auto s = r->prepare(kArtifactsOfCheckout);
    s.bind(1, std::string_view(id));
    while (s.step()) d.artifacts.push_back(ArtifactRef{s.int64(0), s.text(1), s.text(2)});
  }
  {
    auto s = r->prepare(kNewestEventOfCheckout);
    s.bind(1, std::string_view(id));
    d.updated_at = s.step() ? s.text(0) : d.summary.state_at;
  }
  return d;
}

std::vector<ReadPlan> Ledger::explain_reads() {
  const std::pair<const char*, std::string> reads[] = {
      {"checkout by id", kCheckoutById},
      {"items of a checkout", kItemsOfCheckout},
      {"failures of a checkout", kFailuresOfCheckout},
      {"events of a checkout", kEventsOfCheckout},
      {"artifacts of a checkout", kArtifactsOfCheckout},
      {"newest event of a checkout", kNewestEventOfCheckout},
      {"items of a lane", items_sql(" WHERE c.lane = ?")},
      {"items since a time", items_sql(" WHERE li.at >= ?")},
      {"items of a lane since a time", items_sql(" WHERE li.at >= ? AND c.lane = ?")},
      {"failures since a time", failures_sql(" WHERE f.at >= ?")},
      {"checkouts of a lane", kCheckoutsOfLane},
  };
  auto r = read();
  std::vector<ReadPlan> out;
  for (const auto& [name, sql] : reads) {
    ReadPlan p{name, sql, {}};
    auto s = r->prepare("EXPLAIN QUERY PLAN " + sql);
    while (s.step()) p.plan.push_back(s.text(3));
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<CheckoutSummary> Ledger::checkouts(const CheckoutFilter& f) {
  Where w;
  w.add(f.lane, "c.lane = ?");
  w.add(f.state, "s.state = ?");
  w.add(f.since, "c.created_at >= ?");
  w.add(f.until, "c.created_at < ?");
  auto r = read();
  auto s = r->prepare(std::string(kSummarySelect) + w.sql + " ORDER BY c.created_at DESC, c.id DESC LIMIT ?");
  w.bind(s);
  s.bind(static_cast<int>(w.args.size() + 1), std::max<int64_t>(0, f.limit));
  std::vector<CheckoutSummary> out;
  while (s.step()) out.push_back(summary_from(s));
  return out;
}

std::vector<CheckoutSummary> Ledger::unfinished_checkouts() {
  auto r = read();
  auto s = r->prepare(std::string(kSummarySelect) +
                      " WHERE s.state NOT IN ('completed', 'canceled', 'aborted') ORDER BY c.created_at");
  std::vector<CheckoutSummary> out;
  while (s.step()) out.push_back(summary_from(s));
  return out;
}

std::vector<Event> Ledger::events(const std::string& checkout_id, int64_t after_seq, int64_t limit) {
  auto r = read();
  auto s = r->prepare(kEventsOfCheckout);
  s.bind(1, std::string_view(checkout_id)).bind(2, after_seq).bind(3, limit);
  std::vector<Event> out;
  while (s.step()) out.push_back(event_from(s));
  return out;
}

std::vector<Event> Ledger::lane_events(const std::string& lane, int64_t after_gseq, int64_t limit) {
  auto r = read();
  auto s = r->prepare(std::string(kEventSelect) + "WHERE c.lane = ? AND e.gseq > ? ORDER BY e.gseq LIMIT ?");
  s.bind(1, std::string_view(lane)).bind(2, after_gseq).bind(3, limit);
  std::vector<Event> out;
  while (s.step()) out.push_back(event_from(s));
  return out;
}

std::vector<LineItem> Ledger::line_items(const std::string& checkout_id) {
  auto r = read();
  auto s = r->prepare(kItemsOfCheckout);
  s.bind(1, std::string_view(checkout_id));
  std::vector<LineItem> out;
  while (s.step()) out.push_back(item_from(s));
  return out;
}

std::vector<LineItem> Ledger::line_items(const TimeFilter& f) {
  Where w;
  w.add(f.since, "li.at >= ?");
  w.add(f.until, "li.at < ?");
  w.add(f.lane, "c.lane = ?");
  w.add(f.checkout_id, "li.checkout_id = ?");
  auto r = read();
  auto s = r->prepare(items_sql(w.sql));
  w.bind(s);
  s.bind(static_cast<int>(w.args.size() + 1), f.limit);
  std::vector<LineItem> out;
  while (s.step()) out.push_back(item_from(s));
  return out;
}

std::vector<Failure> Ledger::failures(const std::string& checkout_id) {
  auto r = read();
  auto s = r->prepare(kFailuresOfCheckout);
  s.bind(1, std::string_view(checkout_id));
  std::vector<Failure> out;
  while (s.step()) out.push_back(failure_from(s));
  return out;
}

std::vector<Failure> Ledger::failures(const TimeFilter& f) {
  Where w;
  w.add(f.since, "f.at >= ?");
  w.add(f.until, "f.at < ?");
  w.add(f.lane, "c.lane = ?");
  w.add(f.checkout_id, "f.checkout_id = ?");
  auto r = read();
  auto s = r->prepare(failures_sql(w.sql));
  w.bind(s);
  s.bind(static_cast<int>(w.args.size() + 1), f.limit);
  std::vector<Failure> out;
  while (s.step()) out.push_back(failure_from(s));
  return out;
}

std::vector<DayTotal> Ledger::totals_by_day(const TimeFilter& f) {
  Where w;
  w.add(f.since, "li.at >= ?");
  w.add(f.until, "li.at < ?");
  w.add(f.lane, "c.lane = ?");
  auto r = read();
  auto s = r->prepare(
      "SELECT substr(li.at, 1, 10) AS day, c.lane, c.currency, count(DISTINCT li.checkout_id), "
      "count(*) FILTER (WHERE li.voids_line IS NULL) - count(*) FILTER (WHERE li.voids_line IS NOT NULL), "
      "coalesce(sum(CASE WHEN li.voids_line IS NULL THEN li.price_cents ELSE -li.price_cents END), 0) "
      "FROM line_items li JOIN checkouts c ON c.id = li.checkout_id" +
      w.sql + " GROUP BY day, c.lane, c.currency ORDER BY day DESC, c.lane LIMIT ?");
  w.bind(s);
  s.bind(static_cast<int>(w.args.size() + 1), f.limit);
  std::vector<DayTotal> out;
  while (s.step()) out.push_back(DayTotal{s.text(0), s.text(1), s.text(2), s.int64(3), s.int64(4), s.int64(5)});
  return out;
}

std::optional<Product> Ledger::product(const std::string& gtin14) {
  auto r = read();
  auto s = r->prepare(
      "SELECT gtin14, name, price_cents, currency, pack_a_mm, pack_b_mm, pack_c_mm FROM products "
      "WHERE gtin14 = ?");
  s.bind(1, std::string_view(gtin14));
  if (!s.step()) return std::nullopt;
  Product p{s.text(0), s.text(1), s.int64(2), s.text(3), std::nullopt};
  if (!s.is_null(4) && !s.is_null(5) && !s.is_null(6))
    p.pack_mm = std::array<int64_t, 3>{s.int64(4), s.int64(5), s.int64(6)};
  return p;
}

}  // namespace checkout::ledger
