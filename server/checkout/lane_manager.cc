#include "checkout/lane_manager.h"

#include <condition_variable>
#include <thread>

namespace checkout::runner {

struct LaneManager::Lane {
  LaneConfig config;
  RunnerConfig runner_config;
  mutable std::mutex mu;
  mutable std::condition_variable cv;
  std::string state = "starting";  // starting | idle | busy | needs_attention | fault
  std::string message;
  std::optional<std::string> current;   // checkout being run
  std::shared_ptr<RunControl> control;  // of the current checkout
  bool stop = false;
  std::vector<LoadedPlugin> plugins;
  std::thread thread;
};

namespace {

LoadedPlugin describe(const std::shared_ptr<host::PluginLibrary>& lib) {
  const auto& d = lib->descriptor();
  return LoadedPlugin{d.name, std::string(host::kind_name(d.kind)), d.version, lib->path().string(), "", true};
}

}  // namespace

LaneManager::LaneManager(ledger::Ledger& ledger, EventBus& bus, const host::PluginHost& host,
                         std::vector<LaneConfig> lanes, RunnerConfig runner)
    : ledger_(ledger), bus_(bus), journal_(ledger, &bus) {
  for (auto& cfg : lanes) {
    auto lane = std::make_unique<Lane>();
    lane->config = std::move(cfg);
    lane->runner_config = runner;
    Lane* l = lane.get();
    lane->thread = std::thread([this, l, &host] {
      std::unique_ptr<host::RobotDriver> driver;
      std::unique_ptr<host::GraspPlanner> planner;
      std::unique_ptr<host::BarcodeReader> reader;
      std::vector<LoadedPlugin> loaded;
      std::string error;
      // Each role on its own so one bad plugin is reported by name and the
      // others still show as loaded.
      auto load = [&](const PluginChoice& c, checkout_plugin_kind kind, auto make) {
        try {
          auto lib = host.load(c.name, kind);
          make(lib, c.config.dump());
          loaded.push_back(describe(lib));
        } catch (const std::exception& e) {
          loaded.push_back(LoadedPlugin{c.name, std::string(host::kind_name(kind)), "", "", e.what(), false});
          if (error.empty()) error = e.what();
        }
      };
      load(l->config.robot_driver, CHECKOUT_KIND_ROBOT_DRIVER,
           [&](auto lib, const std::string& j) { driver = std::make_unique<host::RobotDriver>(lib, j); });
      load(l->config.grasp_planner, CHECKOUT_KIND_GRASP_PLANNER,
           [&](auto lib, const std::string& j) { planner = std::make_unique<host::GraspPlanner>(lib, j); });
      load(l->config.barcode_reader, CHECKOUT_KIND_BARCODE_READER,
           [&](auto lib, const std::string& j) { reader = std::make_unique<host::BarcodeReader>(lib, j); });
      {
        std::lock_guard g(l->mu);
        l->plugins = loaded;
        l->state = error.empty() ? "idle" : "fault";
        l->message = error;
        l->cv.notify_all();
      }
      std::unique_ptr<CheckoutRunner> runner;
      if (error.empty())
        runner = std::make_unique<CheckoutRunner>(journal_, RunnerPlugins{*driver, *planner, *reader}, l->runner_config);
      while (true) {
        std::string id;
        std::shared_ptr<RunControl> control;
        {
          std::unique_lock g(l->mu);
          l->cv.wait(g, [&] { return l->stop || (l->current && l->state == "busy"); });
          if (l->stop) break;
          id = *l->current;
          control = l->control;
        }
        std::string end_state = "aborted";
        try {
          const auto req = ledger_.checkout(id)->request;
          if (req.contains("scene")) {
            driver->reset_scene(req["scene"].dump());
            journal_.event(id, "scene.reset", req["scene"]);
          }
          end_state = runner->run(id, *control).state;
        } catch (const std::exception& e) {
          // A ledger that cannot be written leaves the checkout unfinished; it is
          // closed as aborted on the next start. Anything else is closed now.
          try {
            journal_.failure(id, "runner_error", e.what(), true);
            journal_.state(id, "aborted", e.what());
          } catch (const std::exception&) {
          }
        }
        std::lock_guard g(l->mu);
        l->current.reset();
        l->control.reset();
        l->state = "idle";
        l->message = end_state == "completed" ? "" : "last checkout ended " + end_state;
        l->cv.notify_all();
      }
    });
    lanes_.push_back(std::move(lane));
  }
  // Plugins load in parallel, but the manager is only usable once every lane knows
  // whether it is in service.
  for (auto& l : lanes_) {
    std::unique_lock g(l->mu);
    l->cv.wait(g, [&] { return l->state != "starting"; });
  }
}

LaneManager::~LaneManager() { shutdown(); }

void LaneManager::shutdown() {
  for (auto& l : lanes_) {
    std::lock_guard g(l->mu);
    l->stop = true;
    if (l->control) l->control->request_shutdown();
    l->cv.notify_all();
  }
  for (auto& l : lanes_)
    if (l->thread.joinable()) l->thread.join();
}

std::vector<std::string> LaneManager::recover_interrupted() {
  std::vector<std::string> ids;
  for (const auto& c : ledger_.unfinished_checkouts()) {
    journal_.failure(c.id, "aborted", "checkoutd stopped while this checkout was " + c.state +
                                          "; the items recorded before are kept", false);
    journal_.state(c.id, "aborted", "interrupted: checkoutd stopped while it ran");
    ids.push_back(c.id);
  }
  return ids;
}

StartOutcome LaneManager::start(const std::string& lane_name, const nlohmann::json& request,
                                const std::string& key, const std::string& request_hash) {
  std::lock_guard start_lock(start_mu_);
  if (!key.empty()) {
    if (auto rec = ledger_.find_idempotency_key(key)) {
      if (rec->request_hash == request_hash) return {StartOutcome::Kind::replayed, rec->checkout_id, ""};
      return {StartOutcome::Kind::key_mismatch, rec->checkout_id,
              "Idempotency-Key '" + key + "' was used for a different request"};
    }
  }
  Lane* lane = nullptr;
  for (auto& l : lanes_)
    if (l->config.name == lane_name) lane = l.get();
  if (!lane) return {StartOutcome::Kind::unknown_lane, "", "no lane named '" + lane_name + "'"};
  std::lock_guard g(lane->mu);
  if (lane->state == "fault")
    return {StartOutcome::Kind::lane_out_of_service, "", "lane '" + lane_name + "' is out of service: " + lane->message};
  if (lane->current)
    return {StartOutcome::Kind::lane_busy, *lane->current, "lane '" + lane_name + "' is running checkout " + *lane->current};
  const std::string id = ledger_.create_checkout(lane_name, request, lane->runner_config.currency,
                                                 key.empty() ? std::nullopt : std::optional<std::string>(key),
                                                 request_hash);
  for (const auto& e : ledger_.events(id, 0)) bus_.publish(e);
  lane->current = id;
  lane->control = std::make_shared<RunControl>();
  lane->state = "busy";
  lane->cv.notify_all();
  return {StartOutcome::Kind::created, id, ""};
}

CancelOutcome LaneManager::cancel(const std::string& id, const std::string& by) {
  const auto c = ledger_.checkout(id);
  if (!c) return CancelOutcome::not_found;
  if (ledger::is_terminal_state(c->state)) return CancelOutcome::already_final;
  for (auto& l : lanes_) {
    std::lock_guard g(l->mu);
    if (l->current == id && l->control) {
      if (!l->control->cancel_requested()) {
        journal_.event(id, "cancel.requested", {{"by", by}});
        if (c->state != "needs_attention") journal_.state(id, "canceling");
      }
      l->control->request_cancel();
      return CancelOutcome::accepted;
    }
  }
  // Not running anywhere (e.g. its lane vanished from the config): close it now.
  journal_.state(id, "canceled", "canceled while no lane was running it");
  return CancelOutcome::accepted;
}

bool LaneManager::resume(const std::string& id, const std::string& by) {
  for (auto& l : lanes_) {
    std::lock_guard g(l->mu);
    if (l->current == id && l->control) {
      const auto c = ledger_.checkout(id);
      if (!c || c->state != "needs_attention") return false;
      journal_.event(id, "resume.requested", {{"by", by}});
      l->control->resume();
      return true;
    }
  }
  return false;
}

std::vector<LaneStatus> LaneManager::lanes() const {
  std::vector<LaneStatus> out;
  for (const auto& l : lanes_) {
    std::lock_guard g(l->mu);
    LaneStatus s{l->config.name, l->state, l->current, l->message};
    if (l->current) {
      if (auto c = ledger_.checkout(*l->current); c && c->state == "needs_attention") {
        s.state = "needs_attention";
        s.message = c->reason;
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<LoadedPlugin> LaneManager::plugins() const {
  std::vector<LoadedPlugin> out;
  for (const auto& l : lanes_) {
    std::lock_guard g(l->mu);
    for (const auto& p : l->plugins) {
      bool seen = false;
      for (const auto& o : out) seen = seen || (o.name == p.name && o.kind == p.kind);
      if (!seen) out.push_back(p);
    }
  }
  return out;
}

void LaneManager::wait_idle(const std::string& lane) const {
  for (const auto& l : lanes_) {
    if (l->config.name != lane) continue;
    std::unique_lock g(l->mu);
    l->cv.wait(g, [&] { return !l->current || l->stop; });
  }
}

}  // namespace checkout::runner
