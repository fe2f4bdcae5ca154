#include "app/api_adapter.h"

#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "http/response_cache.h"

namespace checkout::app {
using nlohmann::json;

namespace {

http::Event to_http(const ledger::Event& e) {
  http::Event h;
  h.checkout_id = e.checkout_id;
  h.lane = e.lane;
  h.seq = e.seq;
  h.type = e.type;
  h.payload = e.payload;
  h.time = e.at;
  h.terminal = e.type == "checkout.state" && ledger::is_terminal_state(e.payload.value("state", ""));
  return h;
}

std::vector<http::LineItem> to_http(const std::vector<ledger::LineItem>& rows) {
  std::set<std::pair<std::string, int64_t>> voided;
  for (const auto& r : rows)
    if (r.voids_line) voided.insert({r.checkout_id, *r.voids_line});
  std::vector<http::LineItem> out;
  for (const auto& r : rows) {
    http::LineItem i;
    i.line = r.line_no;
    i.checkout_id = r.checkout_id;
    i.lane = r.lane;
    i.gtin14 = r.gtin14;
    i.symbology = r.symbology;
    i.raw_text = r.raw_text;
    i.name = r.name.value_or("");
    i.price_cents = r.price_cents;
    i.currency = r.currency;
    i.time = r.at;
    i.event_seq = r.event_seq;
    i.voided = voided.count({r.checkout_id, r.line_no}) > 0 || r.voids_line.has_value();
    out.push_back(std::move(i));
  }
  return out;
}

http::Failure to_http(const ledger::Failure& f) {
  return http::Failure{f.checkout_id, f.lane, f.kind, f.message, f.needs_attention, f.at, f.event_seq};
}

ledger::TimeFilter time_filter(const http::QueryFilter& f) {
  ledger::TimeFilter t;
  t.since = f.since;
  t.until = f.until;
  t.lane = f.lane;
  t.checkout_id = f.checkout_id;
  t.limit = static_cast<int64_t>(f.limit);
  return t;
}

// A checkout id or artifact file name: starts with a letter or digit (so never
// "." or ".."), then letters, digits, '-', '_' and '.'.
bool safe_artifact_name(const std::string& n) {
  return !n.empty() && n.size() < 128 && std::isalnum(static_cast<unsigned char>(n[0])) &&
         n.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.") == std::string::npos &&
         n.find("..") == std::string::npos;
}

// A ledger that cannot be used now (full disk, read-only, I/O error) is the
// server being unavailable (503, retry later), not a bug in the request (500).
template <class F>
auto ledger_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ledger::LedgerError& e) {
    if (e.storage_failure()) throw http::BackendUnavailable(std::string("the ledger cannot be used now: ") + e.what());
    throw;
  }
}

}  // namespace

ApiAdapter::ApiAdapter(ledger::Ledger& ledger, runner::LaneManager& lanes, runner::EventBus& bus,
                       const host::PluginHost& host, std::filesystem::path artifacts_root, std::string version)
    : ledger_(ledger), lanes_(lanes), bus_(bus), host_(host), artifacts_root_(std::move(artifacts_root)),
      version_(std::move(version)) {}

std::string ApiAdapter::request_hash(const json& body) {
  std::ostringstream s;
  s << std::hex << http::fnv1a(body.dump());
  return s.str();
}

http::Health ApiAdapter::health() {
  http::Health h;
  h.version = version_;
  const ledger::LedgerHealth lh = ledger_.health();
  h.ledger_ok = lh.readable && lh.integrity_ok;
  h.ledger_writable = lh.writable;
  h.ledger_message = lh.message;
  if (!h.ledger_ok) h.problems.push_back("ledger: " + lh.message);
  else if (!lh.writable) h.problems.push_back("the ledger cannot be written (disk full or read-only?): " + lh.message);
  for (const auto& p : lanes_.plugins())
    if (p.loaded) h.plugins_loaded.push_back(p.name);
  if (h.plugins_loaded.empty()) h.problems.push_back("no plugin is loaded");
  for (const auto& l : lanes_.lanes()) {
    ++h.lanes;
    if (l.state != "fault") ++h.lanes_in_service;
  }
  if (h.lanes_in_service == 0) h.problems.push_back("every lane is out of service");
  if (shipper_)
    if (auto lag = shipper_->degraded()) h.degraded.push_back("degraded: " + *lag);
  return h;
}

http::StartResult ApiAdapter::start_checkout(const http::StartRequest& req) {
  return ledger_call([&] { return start_checkout_unguarded(req); });
}

http::StartResult ApiAdapter::start_checkout_unguarded(const http::StartRequest& req) {
  json stored = req.body;
  const auto out = lanes_.start(req.lane, stored, req.idempotency_key, request_hash(req.body), req.principal);
  http::StartResult r;
  using K = runner::StartOutcome::Kind;
  using O = http::StartResult::Outcome;
  switch (out.kind) {
    case K::created: r.outcome = O::created; break;
    case K::replayed: r.outcome = O::replayed; break;
    case K::key_mismatch: r.outcome = O::key_mismatch; break;
    case K::lane_busy: r.outcome = O::lane_busy; break;
    case K::unknown_lane: r.outcome = O::unknown_lane; break;
    case K::lane_out_of_service: r.outcome = O::lane_busy; break;
  }
  r.message = out.message;
  if (!out.checkout_id.empty()) r.checkout = get_checkout(out.checkout_id);
  return r;
}

std::optional<http::Checkout> ApiAdapter::get_checkout(const std::string& id) {
  return ledger_call([&] { return get_checkout_unguarded(id); });
}

std::optional<http::Checkout> ApiAdapter::get_checkout_unguarded(const std::string& id) {
  if (auto cached = finished_.get(id)) return cached;
  const auto d = ledger_.checkout_detail(id);
  if (!d) return std::nullopt;
  const ledger::CheckoutSummary& c = d->summary;
  http::Checkout h;
  h.id = c.id;
  h.lane = c.lane;
  h.started_by = c.started_by;
  h.state = c.state;
  h.reason = c.reason;
  h.created_at = c.created_at;
  // updated_at is the newest event of any kind, not only the newest state change.
  h.updated_at = d->updated_at;
  h.last_seq = c.last_seq;
  h.items = to_http(d->items);
  for (const auto& f : d->failures) h.failures.push_back(to_http(f));
  for (const auto& a : d->artifacts)
    h.artifacts.push_back(
        {a.name, a.event_type == "grasp.planned" ? "grasp_overlay" : "barcode_crop", "image/png", a.event_seq});
  h.total_cents = c.total_cents;
  h.currency = c.currency;
  h.request = c.request;
  finished_.put(h);
  return h;
}

http::CancelResult ApiAdapter::cancel_checkout(const std::string& id, const std::string& principal) {
  http::CancelResult r;
  switch (ledger_call([&] { return lanes_.cancel(id, principal); })) {
    case runner::CancelOutcome::accepted: r.outcome = http::CancelResult::Outcome::accepted; break;
    case runner::CancelOutcome::already_final: r.outcome = http::CancelResult::Outcome::already_final; break;
    case runner::CancelOutcome::not_found: r.outcome = http::CancelResult::Outcome::not_found; return r;
  }
  r.checkout = get_checkout(id);
  return r;
}

http::ResumeResult ApiAdapter::resume_checkout(const std::string& id, const std::string& principal) {
  http::ResumeResult r;
  if (!ledger_.checkout(id)) {
    r.outcome = http::ResumeResult::Outcome::not_found;
    return r;
  }
  r.outcome = ledger_call([&] { return lanes_.resume(id, principal); }) ? http::ResumeResult::Outcome::accepted
                                                                          : http::ResumeResult::Outcome::not_waiting;
  r.checkout = get_checkout(id);
  return r;
}

std::optional<std::vector<http::Event>> ApiAdapter::events(const std::string& id, std::int64_t after_seq,
                                                           std::size_t limit) {
  if (!ledger_.checkout(id)) return std::nullopt;
  std::vector<http::Event> out;
  for (const auto& e : ledger_.events(id, after_seq, static_cast<int64_t>(limit))) out.push_back(to_http(e));
  return out;
}

std::vector<http::CheckoutSummary> ApiAdapter::list_checkouts(const http::QueryFilter& f) {
  ledger::CheckoutFilter lf;
  lf.lane = f.lane;
  lf.state = f.state;
  lf.since = f.since;
  lf.until = f.until;
  lf.limit = static_cast<int64_t>(f.limit);
  std::vector<http::CheckoutSummary> out;
  for (const auto& c : ledger_.checkouts(lf))
    out.push_back({c.id, c.lane, c.state, c.created_at, c.state_at, c.item_count, c.total_cents, c.currency});
  return out;
}

std::vector<http::LineItem> ApiAdapter::ledger_items(const http::QueryFilter& f) {
  return ledger_call([&] { return to_http(ledger_.line_items(time_filter(f))); });
}

std::vector<http::Failure> ApiAdapter::ledger_failures(const http::QueryFilter& f) {
  const auto rows = ledger_call([&] { return ledger_.failures(time_filter(f)); });
  std::vector<http::Failure> out;
  for (const auto& r : rows)
    if (!f.needs_person || *f.needs_person == r.needs_attention) out.push_back(to_http(r));
  return out;
}

std::vector<http::TotalsRow> ApiAdapter::ledger_totals_by_day(const http::QueryFilter& f) {
  std::vector<http::TotalsRow> out;
  for (const auto& d : ledger_.totals_by_day(time_filter(f)))
    out.push_back({d.day, d.lane, d.checkouts, d.items, d.total_cents, d.currency});
  return out;
}

std::vector<http::Lane> ApiAdapter::lanes() {
  std::vector<http::Lane> out;
  for (const auto& l : lanes_.lanes()) out.push_back({l.name, l.state, l.current_checkout, l.message});
  return out;
}

std::vector<http::PluginInfo> ApiAdapter::plugins() {
  std::vector<http::PluginInfo> out;
  std::set<std::string> seen;
  for (const auto& p : lanes_.plugins()) {
    out.push_back({p.name, p.kind, p.version, p.file, p.loaded, p.error, p.process});
    seen.insert(p.name);
  }
  // Plugins installed but not used by any lane, from their manifests.
  for (const auto& m : host_.list())
    if (!seen.count(m.name))
      out.push_back({m.name, m.kind, m.version, m.library.string(), false, "", ""});
  return out;
}

std::optional<http::Artifact> ApiAdapter::artifact(const std::string& id, const std::string& name) {
  if (!safe_artifact_name(name) || !safe_artifact_name(id)) return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(artifacts_root_ / id / name, ec)) return std::nullopt;
  std::ifstream in(artifacts_root_ / id / name, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return http::Artifact{"image/png", bytes.str()};
}

std::string ApiAdapter::metrics_text() {
  const ledger::LedgerHealth lh = ledger_.health();
  std::ostringstream m;
  m << "# HELP checkoutd_ledger_ok 1 when the ledger passes quick_check.\n# TYPE checkoutd_ledger_ok gauge\n"
    << "checkoutd_ledger_ok " << (lh.readable && lh.integrity_ok ? 1 : 0) << "\n"
    << "# HELP checkoutd_ledger_writable 0 while writes to the ledger fail.\n# TYPE checkoutd_ledger_writable gauge\n"
    << "checkoutd_ledger_writable " << (lh.writable ? 1 : 0) << "\n";
  m << "# HELP checkoutd_lane_state Lanes by state (1 = the lane is in that state).\n"
    << "# TYPE checkoutd_lane_state gauge\n";
  for (const auto& l : lanes_.lanes())
    for (const char* s : {"idle", "busy", "needs_attention", "fault"})
      m << "checkoutd_lane_state{lane=\"" << l.name << "\",state=\"" << s << "\"} " << (l.state == s ? 1 : 0) << "\n";
  if (shipper_) m << shipper_->metrics_text();
  return m.str();
}

namespace {
class BusSubscription : public http::Subscription {
 public:
  explicit BusSubscription(std::unique_ptr<runner::EventBus::Subscription> s) : s_(std::move(s)) {}

 private:
  std::unique_ptr<runner::EventBus::Subscription> s_;
};
}  // namespace

std::unique_ptr<http::Subscription> ApiAdapter::subscribe(const http::StreamTopic& topic,
                                                          std::function<void(const http::Event&)> on_event) {
  const bool lane = topic.kind == http::StreamTopic::Kind::lane;
  auto cb = [on_event = std::move(on_event)](const ledger::Event& e) { on_event(to_http(e)); };
  return std::make_unique<BusSubscription>(bus_.subscribe(lane ? "" : topic.id, lane ? topic.id : "", cb));
}

}  // namespace checkout::app
