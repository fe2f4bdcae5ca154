#pragma once

// An in-memory ApiBackend for tests and benchmarks of the HTTP layer: lanes,
// idempotent starts, events with live subscribers, items, failures, artifacts,
// and fault injection (fail the Nth call).

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "http/api_backend.h"

namespace checkout::http::testing {

class FakeApiBackend : public ApiBackend {
 public:
  FakeApiBackend() { lanes_ = {{"lane-1", "idle", std::nullopt, ""}, {"lane-2", "idle", std::nullopt, ""}}; }

  /// Every backend call counts; call number `n` (1-based) throws runtime_error.
  void fail_call(int n) { fail_at_ = n; calls_ = 0; }
  int calls() const { return calls_.load(); }

  Health health() override {
    tick();
    Health h;
    h.version = "0.1.0-test";
    h.ledger_ok = ledger_ok;
    h.ledger_message = ledger_ok ? "" : "disk I/O error";
    h.plugins_loaded = {"fake_grasp", "fake_reader"};
    std::lock_guard lock(mutex_);
    h.problems = health_problems;
    return h;
  }

  StartResult start_checkout(const StartRequest& r) override {
    tick();
    std::lock_guard lock(mutex_);
    auto k = keys_.find(r.idempotency_key);
    if (k != keys_.end()) {
      if (k->second.first != r.body) return {StartResult::Outcome::key_mismatch, std::nullopt, ""};
      return {StartResult::Outcome::replayed, checkouts_.at(k->second.second), ""};
    }
    Lane* lane = find_lane(r.lane);
    if (!lane) return {StartResult::Outcome::unknown_lane, std::nullopt, "no lane " + r.lane};
    if (lane->current_checkout)
      return {StartResult::Outcome::lane_busy, checkouts_.at(*lane->current_checkout), ""};
    Checkout c;
    c.id = "co-" + std::to_string(++next_id_);
    c.lane = r.lane;
    c.state = "accepted";
    c.created_at = c.updated_at = "2026-12-14T02:00:00.000Z";
    c.currency = "EUR";
    c.request = r.body;
    checkouts_[c.id] = c;
    keys_[r.idempotency_key] = {r.body, c.id};
    lane->current_checkout = c.id;
    lane->state = "busy";
    events_[c.id];
    if (start_delay) std::this_thread::sleep_for(*start_delay);
    return {StartResult::Outcome::created, c, ""};
  }

  std::optional<Checkout> get_checkout(const std::string& id) override {
    tick();
    std::lock_guard lock(mutex_);
    auto it = checkouts_.find(id);
    if (it == checkouts_.end()) return std::nullopt;
    return it->second;
  }

  CancelResult cancel_checkout(const std::string& id, const std::string&) override {
    tick();
    std::unique_lock lock(mutex_);
    auto it = checkouts_.find(id);
    if (it == checkouts_.end()) return {CancelResult::Outcome::not_found, std::nullopt};
    if (is_final(it->second.state)) return {CancelResult::Outcome::already_final, it->second};
    lock.unlock();
    append(id, "checkout.state", {{"state", "canceling"}});
    return {CancelResult::Outcome::accepted, get_checkout(id)};
  }

  ResumeResult resume_checkout(const std::string& id, const std::string&) override {
    tick();
    std::unique_lock lock(mutex_);
    auto it = checkouts_.find(id);
    if (it == checkouts_.end()) return {ResumeResult::Outcome::not_found, std::nullopt};
    if (it->second.state != "needs_attention") return {ResumeResult::Outcome::not_waiting, it->second};
    lock.unlock();
    append(id, "checkout.state", {{"state", "executing"}});
    return {ResumeResult::Outcome::accepted, get_checkout(id)};
  }

  std::optional<std::vector<Event>> events(const std::string& id, std::int64_t after, std::size_t limit) override {
    tick();
    std::lock_guard lock(mutex_);
    auto it = events_.find(id);
    if (it == events_.end()) return std::nullopt;
    std::vector<Event> out;
    for (const Event& e : it->second) {
      if (e.seq > after && out.size() < limit) out.push_back(e);
    }
    return out;
  }

  std::vector<CheckoutSummary> list_checkouts(const QueryFilter& f) override {
    tick();
    std::lock_guard lock(mutex_);
    std::vector<CheckoutSummary> out;
    for (auto it = checkouts_.rbegin(); it != checkouts_.rend() && out.size() < f.limit; ++it) {
      const Checkout& c = it->second;
      if ((f.lane && *f.lane != c.lane) || (f.state && *f.state != c.state)) continue;
      out.push_back({c.id, c.lane, c.state, c.created_at, c.updated_at, static_cast<std::int64_t>(c.items.size()),
                     c.total_cents, c.currency});
    }
    return out;
  }

  std::vector<LineItem> ledger_items(const QueryFilter& f) override {
    tick();
    {
      std::lock_guard lock(mutex_);
      last_filter = f;
    }
    std::lock_guard lock(mutex_);
    std::vector<LineItem> out;
    for (const auto& [id, c] : checkouts_) {
      for (const LineItem& i : c.items) {
        if ((f.lane && *f.lane != i.lane) || (f.checkout_id && *f.checkout_id != i.checkout_id)) continue;
        if (out.size() < f.limit) out.push_back(i);
      }
    }
    return out;
  }

  std::vector<Failure> ledger_failures(const QueryFilter& f) override {
    tick();
    std::lock_guard lock(mutex_);
    std::vector<Failure> out;
    for (const auto& [id, c] : checkouts_) {
      for (const Failure& x : c.failures) {
        if (f.needs_person && *f.needs_person != x.needs_person) continue;
        if (out.size() < f.limit) out.push_back(x);
      }
    }
    return out;
  }

  std::vector<TotalsRow> ledger_totals_by_day(const QueryFilter&) override {
    tick();
    std::lock_guard lock(mutex_);
    TotalsRow row{"2026-12-14", "lane-1", 0, 0, 0, "EUR"};
    for (const auto& [id, c] : checkouts_) {
      ++row.checkouts;
      row.items += static_cast<std::int64_t>(c.items.size());
      row.total_cents += c.total_cents;
    }
    return {row};
  }

  std::vector<Lane> lanes() override {
    tick();
    std::lock_guard lock(mutex_);
    return lanes_;
  }

  std::vector<PluginInfo> plugins() override {
    tick();
    return {{"fake_grasp", "grasp_planner", "1.0", "libfake_grasp.so", true, "", "in_process"}};
  }

  std::optional<Artifact> artifact(const std::string& id, const std::string& name) override {
    tick();
    std::lock_guard lock(mutex_);
    auto it = artifacts_.find({id, name});
    if (it == artifacts_.end()) return std::nullopt;
    return it->second;
  }

  std::string metrics_text() override { return "checkoutd_test_metric 1\n"; }

  std::unique_ptr<Subscription> subscribe(const StreamTopic& topic,
                                          std::function<void(const Event&)> on_event) override {
    tick();
    std::lock_guard lock(publish_mutex_);
    const int id = ++next_sub_;
    subs_[id] = {topic, std::move(on_event)};
    return std::make_unique<Sub>(this, id);
  }

  // ---- test controls (not part of ApiBackend) ----

  /// Health::problems to report (guarded by the backend's mutex: set before requests).
  std::vector<std::string> health_problems;
  /// The filter of the newest ledger_items call.
  std::optional<QueryFilter> last_filter;

  /// Appends an event (durable first, then announced), updating the state on
  /// "checkout.state" events; returns its seq.
  std::int64_t append(const std::string& id, const std::string& type, nlohmann::json payload = nlohmann::json::object()) {
    std::lock_guard publish(publish_mutex_);  // announce in seq order
    Event e;
    {
      std::lock_guard lock(mutex_);
      Checkout& c = checkouts_.at(id);
      e.checkout_id = id;
      e.lane = c.lane;
      e.seq = static_cast<std::int64_t>(events_[id].size()) + 1;
      e.type = type;
      e.payload = std::move(payload);
      e.time = "2026-12-14T02:00:01.000Z";
      if (type == "checkout.state") {
        c.state = e.payload.at("state");
        e.terminal = is_final(c.state);
        if (e.terminal) {
          Lane* lane = find_lane(c.lane);
          lane->current_checkout.reset();
          lane->state = "idle";
        }
      }
      if (type == "item.added") {
        LineItem i{static_cast<std::int64_t>(c.items.size()) + 1, id, c.lane, e.payload.value("gtin14", ""), "EAN-13",
                   e.payload.value("gtin14", ""), e.payload.value("name", ""), e.payload.value("price_cents", 0),
                   "EUR", e.time, e.seq, false};
        c.items.push_back(i);
        c.total_cents += *i.price_cents;
      }
      if (type == "failure") {
        c.failures.push_back({id, c.lane, e.payload.value("kind", ""), e.payload.value("message", ""),
                              e.payload.value("needs_person", false), e.time, e.seq});
      }
      c.last_seq = e.seq;
      events_[id].push_back(e);
    }
    if (!silent) {
      for (auto& [sid, s] : subs_) {
        const bool match = s.topic.kind == StreamTopic::Kind::checkout ? s.topic.id == e.checkout_id
                                                                        : s.topic.id == e.lane;
        if (match) s.callback(e);
      }
    }
    return e.seq;
  }

  void add_artifact(const std::string& id, const std::string& name, std::string bytes) {
    std::lock_guard lock(mutex_);
    artifacts_[{id, name}] = {"image/png", std::move(bytes)};
    checkouts_.at(id).artifacts.push_back({name, "grasp_overlay", "image/png", 0});
  }

  std::size_t subscriber_count() {
    std::lock_guard lock(publish_mutex_);
    return subs_.size();
  }

  std::atomic<bool> ledger_ok{true};
  /// When true, append() stores events but announces none (a missed announcement).
  std::atomic<bool> silent{false};
  std::optional<std::chrono::milliseconds> start_delay;

 private:
  struct Sub : Subscription {
    Sub(FakeApiBackend* b, int id) : backend(b), id(id) {}
    ~Sub() override {
      std::lock_guard lock(backend->publish_mutex_);
      backend->subs_.erase(id);
    }
    FakeApiBackend* backend;
    int id;
  };
  struct SubEntry {
    StreamTopic topic;
    std::function<void(const Event&)> callback;
  };

  static bool is_final(const std::string& s) { return s == "completed" || s == "canceled" || s == "aborted"; }

  Lane* find_lane(const std::string& name) {
    for (Lane& l : lanes_) {
      if (l.name == name) return &l;
    }
    return nullptr;
  }

  void tick() {
    if (++calls_ == fail_at_) throw std::runtime_error("injected backend failure");
  }

  std::mutex mutex_;
  std::mutex publish_mutex_;
  std::vector<Lane> lanes_;
  std::map<std::string, Checkout> checkouts_;
  std::map<std::string, std::vector<Event>> events_;
  std::map<std::string, std::pair<nlohmann::json, std::string>> keys_;
  std::map<std::pair<std::string, std::string>, Artifact> artifacts_;
  std::map<int, SubEntry> subs_;
  int next_id_ = 0;
  int next_sub_ = 0;
  std::atomic<int> calls_{0};
  std::atomic<int> fail_at_{-1};
};

}  // namespace checkout::http::testing
