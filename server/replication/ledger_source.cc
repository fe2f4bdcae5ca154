#include "replication/ledger_source.h"

#include <cassert>
#include <stdexcept>

namespace checkout::replication {
namespace {

// The derived rows carry the `at` of their event (same transaction, same clock
// reading), so the time indexes find a batch's rows without a full scan; the join
// on (checkout_id, seq) then keeps exactly the batch's events.
constexpr const char* kEvents = R"sql(
  SELECT coalesce(json_group_array(json_object('gseq', e.gseq, 'checkout_id', e.checkout_id,
           'lane', c.lane, 'seq', e.seq, 'at', e.at, 'type', e.type, 'payload', json(e.payload))), '[]'),
         count(*), min(e.at), max(e.at)
  FROM events e JOIN checkouts c ON c.id = e.checkout_id
  WHERE e.gseq > ?1 AND e.gseq <= ?2)sql";

constexpr const char* kCheckouts = R"sql(
  SELECT coalesce(json_group_array(json_object('gseq', e.gseq, 'id', c.id, 'lane', c.lane,
           'created_at', c.created_at, 'currency', c.currency, 'request', json(c.request_json))), '[]')
  FROM events e JOIN checkouts c ON c.id = e.checkout_id
  WHERE e.gseq > ?1 AND e.gseq <= ?2 AND e.seq = 1)sql";

constexpr const char* kLineItems = R"sql(
  SELECT coalesce(json_group_array(json_object('gseq', e.gseq, 'checkout_id', li.checkout_id,
           'line_no', li.line_no, 'gtin14', li.gtin14, 'symbology', li.symbology,
           'raw_text', li.raw_text, 'name', li.name, 'price_cents', li.price_cents,
           'voids_line', li.voids_line, 'at', li.at)), '[]')
  FROM line_items li JOIN events e ON e.checkout_id = li.checkout_id AND e.seq = li.event_seq
  WHERE li.at >= ?3 AND li.at <= ?4 AND e.gseq > ?1 AND e.gseq <= ?2)sql";

constexpr const char* kFailures = R"sql(
  SELECT coalesce(json_group_array(json_object('gseq', e.gseq, 'checkout_id', f.checkout_id,
           'kind', f.kind, 'message', f.message, 'needs_attention', json(iif(f.needs_attention, 'true', 'false')),
           'at', f.at)), '[]')
  FROM failures f JOIN events e ON e.checkout_id = f.checkout_id AND e.seq = f.event_seq
  WHERE f.at >= ?3 AND f.at <= ?4 AND e.gseq > ?1 AND e.gseq <= ?2)sql";

}  // namespace

LedgerSource::LedgerSource(const std::filesystem::path& ledger) : db_(ledger, true) {}

int64_t LedgerSource::max_gseq() {
  auto s = db_.prepare("SELECT coalesce(max(gseq), 0) FROM events");
  s.step();
  return s.int64(0);
}

std::string LedgerSource::event_at(int64_t gseq) {
  auto s = db_.prepare("SELECT at FROM events WHERE gseq = ?");
  s.bind(1, gseq);
  return s.step() ? s.text(0) : std::string();
}

Batch LedgerSource::read(int64_t after_gseq, int64_t limit) {
  assert(limit >= 1);
  Batch b;
  b.lo = after_gseq;
  // One read transaction: the four statements see the same snapshot.
  db_.exec("BEGIN");
  try {
    auto hi = db_.prepare(
        "SELECT max(gseq) FROM (SELECT gseq FROM events WHERE gseq > ? ORDER BY gseq LIMIT ?)");
    hi.bind(1, after_gseq).bind(2, limit);
    hi.step();
    b.hi = hi.is_null(0) ? after_gseq : hi.int64(0);
    if (b.hi > b.lo) {
      auto ev = db_.prepare(kEvents);
      ev.bind(1, b.lo).bind(2, b.hi);
      ev.step();
      b.events_json = ev.text(0);
      b.events = ev.int64(1);
      const std::string first_at = ev.text(2);
      b.last_event_at = event_at(b.hi);
      const std::string last_at = ev.text(3);
      auto one = [&](const char* sql, bool by_time, std::string& out) {
        auto s = db_.prepare(sql);
        s.bind(1, b.lo).bind(2, b.hi);
        if (by_time) s.bind(3, std::string_view(first_at)).bind(4, std::string_view(last_at));
        s.step();
        out = s.text(0);
      };
      one(kCheckouts, false, b.checkouts_json);
      one(kLineItems, true, b.line_items_json);
      one(kFailures, true, b.failures_json);
    }
    db_.exec("COMMIT");
  } catch (...) {
    db_.exec("ROLLBACK");
    throw;
  }
  return b;
}

}  // namespace checkout::replication
