#include "replication/chain_queries.h"

#include <openssl/evp.h>

#include <memory>

#include "ledger/sqlite.h"
#include "replication/central.h"

namespace checkout::replication {
namespace {

using nlohmann::json;

// Both sides feed the same canonical line per event; json::dump() sorts keys, so
// SQLite's text and PostgreSQL's jsonb of one payload give the same bytes.
class EventHasher {
 public:
  EventHasher() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr);
  }
  void add(int64_t gseq, const std::string& checkout_id, const std::string& lane, int64_t seq,
           const std::string& at, const std::string& type, const std::string& payload) {
    const std::string line = std::to_string(gseq) + '\t' + checkout_id + '\t' + lane + '\t' +
                             std::to_string(seq) + '\t' + at + '\t' + type + '\t' +
                             json::parse(payload).dump() + '\n';
    EVP_DigestUpdate(ctx_.get(), line.data(), line.size());
    ++count_;
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), md, &n);
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (unsigned i = 0; i < n; ++i) {
      s += digits[md[i] >> 4];
      s += digits[md[i] & 15];
    }
    return s;
  }
  int64_t count() const { return count_; }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
  int64_t count_ = 0;
};

constexpr int64_t kPage = 5000;

void hash_local(ledger::Connection& db, int64_t up_to, EventHasher& h) {
  int64_t after = 0;
  while (true) {
    auto s = db.prepare(
        "SELECT e.gseq, e.checkout_id, c.lane, e.seq, e.at, e.type, e.payload FROM events e "
        "JOIN checkouts c ON c.id = e.checkout_id WHERE e.gseq > ? AND e.gseq <= ? ORDER BY e.gseq "
        "LIMIT ?");
    s.bind(1, after).bind(2, up_to).bind(3, kPage);
    int64_t n = 0;
    while (s.step()) {
      h.add(s.int64(0), s.text(1), s.text(2), s.int64(3), s.text(4), s.text(5), s.text(6));
      after = s.int64(0);
      ++n;
    }
    if (n < kPage) return;
  }
}

void hash_central(PgConnection& db, const std::string& store, int64_t up_to, EventHasher& h) {
  int64_t after = 0;
  while (true) {
    auto r = db.exec(
        "SELECT gseq, checkout_id, lane, seq, to_char(at AT TIME ZONE 'UTC', "
        "'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), "
        "type, payload::text FROM events WHERE store_id = $1 AND gseq > $2 AND gseq <= $3 ORDER BY "
        "gseq LIMIT " +
            std::to_string(kPage),
        {store, std::to_string(after), std::to_string(up_to)});
    for (int i = 0; i < r.rows(); ++i) {
      h.add(r.int64(i, 0), r.text(i, 1), r.text(i, 2), r.int64(i, 3), r.text(i, 4), r.text(i, 5),
            r.text(i, 6));
      after = r.int64(i, 0);
    }
    if (r.rows() < kPage) return;
  }
}

TableCounts local_counts(ledger::Connection& db, int64_t up_to) {
  TableCounts c;
  auto one = [&](const char* sql) {
    auto s = db.prepare(sql);
    s.bind(1, up_to);
    s.step();
    return s.int64(0);
  };
  c.events = one("SELECT count(*) FROM events WHERE gseq <= ?");
  c.checkouts = one("SELECT count(*) FROM events WHERE gseq <= ? AND seq = 1");
  c.line_items =
      one("SELECT count(*) FROM line_items li JOIN events e ON e.checkout_id = li.checkout_id AND "
          "e.seq = li.event_seq "
          "WHERE e.gseq <= ?");
  c.failures =
      one("SELECT count(*) FROM failures f JOIN events e ON e.checkout_id = f.checkout_id AND "
          "e.seq = f.event_seq "
          "WHERE e.gseq <= ?");
  return c;
}

// Every central row of the store, also any past the cursor (there must be none).
TableCounts central_counts(PgConnection& db, const std::string& store) {
  auto r = db.exec(
      "SELECT (SELECT count(*) FROM events WHERE store_id = $1), (SELECT count(*) FROM checkouts "
      "WHERE store_id = $1), "
      "(SELECT count(*) FROM line_items WHERE store_id = $1), (SELECT count(*) FROM failures WHERE "
      "store_id = $1)",
      {store});
  return TableCounts{r.int64(0, 0), r.int64(0, 1), r.int64(0, 2), r.int64(0, 3)};
}

json counts_json(const TableCounts& c) {
  return {{"events", c.events},
          {"checkouts", c.checkouts},
          {"line_items", c.line_items},
          {"failures", c.failures}};
}

}  // namespace

std::vector<StoreDayTotal> totals_by_store_day(PgConnection& db, const TotalsFilter& f) {
  auto r = db.exec(
      "SELECT store_id, day::text, currency, checkouts, items, total_cents, unpriced_items FROM "
      "sales_by_store_day "
      "WHERE ($1::text IS NULL OR store_id = $1) AND ($2::date IS NULL OR day >= $2::date) "
      "AND ($3::date IS NULL OR day < $3::date) ORDER BY store_id, day, currency",
      {f.store_id, f.since, f.until});
  std::vector<StoreDayTotal> out;
  for (int i = 0; i < r.rows(); ++i)
    out.push_back({r.text(i, 0), r.text(i, 1), r.text(i, 2), r.int64(i, 3), r.int64(i, 4),
                   r.int64(i, 5), r.int64(i, 6)});
  return out;
}

json VerifyReport::to_json() const {
  return {{"store_id", store_id},
          {"agree", agree()},
          {"central_gseq", central_gseq},
          {"local_gseq", local_gseq},
          {"lag_events", local_gseq - central_gseq},
          {"local", counts_json(local)},
          {"central", counts_json(central)},
          {"local_sha256", local_hash},
          {"central_sha256", central_hash},
          {"problems", problems}};
}

VerifyReport verify_store(PgConnection& db, const std::string& store_id,
                          const std::filesystem::path& ledger) {
  VerifyReport rep;
  rep.store_id = store_id;
  ledger::Connection local(ledger, true);
  // One snapshot of the ledger for counts and hash, however long the hash takes.
  local.exec("BEGIN");
  {
    auto s = local.prepare("SELECT coalesce(max(gseq), 0) FROM events");
    s.step();
    rep.local_gseq = s.int64(0);
  }
  // Repeatable read: the central counts and hash see one state, while stores ship on.
  PgTransaction tx(db);
  db.exec("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ");
  const auto cur = store_cursor(db, store_id);
  if (!cur) {
    rep.problems.push_back("store '" + store_id + "' has never shipped to this database");
    local.exec("ROLLBACK");
    return rep;
  }
  rep.central_gseq = cur->last_gseq;
  if (rep.central_gseq > rep.local_gseq)
    rep.problems.push_back("the central copy goes to gseq " + std::to_string(rep.central_gseq) +
                           ", past this ledger's last event " + std::to_string(rep.local_gseq));
  rep.local = local_counts(local, rep.central_gseq);
  rep.central = central_counts(db, store_id);
  EventHasher lh, ch;
  hash_local(local, rep.central_gseq, lh);
  hash_central(db, store_id, rep.central_gseq, ch);
  local.exec("ROLLBACK");
  tx.commit();
  rep.local_hash = lh.hex();
  rep.central_hash = ch.hex();
  auto differ = [&](const char* table, int64_t l, int64_t c) {
    if (l != c)
      rep.problems.push_back(std::string(table) + ": " + std::to_string(l) +
                             " in the ledger up to gseq " + std::to_string(rep.central_gseq) +
                             ", " + std::to_string(c) + " in the central copy");
  };
  differ("events", rep.local.events, rep.central.events);
  differ("checkouts", rep.local.checkouts, rep.central.checkouts);
  differ("line_items", rep.local.line_items, rep.central.line_items);
  differ("failures", rep.local.failures, rep.central.failures);
  if (rep.local_hash != rep.central_hash)
    rep.problems.push_back("the events differ (SHA-256 over gseq order)");
  return rep;
}

}  // namespace checkout::replication
