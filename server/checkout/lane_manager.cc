#include "checkout/lane_manager.h"

#include <iostream>
#include <type_traits>

#include "plugin_host/isolated_plugins.h"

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
  // Since when a cancel or shutdown waits for the current checkout's safe point.
  std::optional<std::chrono::steady_clock::time_point> stop_asked;
  bool abandoned = false;  // left in a hung plugin call; the thread is detached
  bool finished = false;   // the thread has returned
  // The lane's plugins while its thread runs, for interrupt().
  std::vector<host::Interruptible*> live;
  bool interrupted = false;  // the current stop killed the workers already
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
                         std::vector<LaneConfig> lanes, RunnerConfig runner, LaneOptions options)
    : ledger_(ledger), bus_(bus), journal_(ledger, &bus), options_(std::move(options)) {
  for (auto& cfg : lanes) {
    auto lane = std::make_shared<Lane>();
    lane->config = std::move(cfg);
    lane->runner_config = runner;
    // The thread owns a reference: once abandoned it may outlive the manager's
    // vector (it can never outlive the process's ledger and bus: main exits).
    lane->thread = std::thread([this, l = lane, &host] {
      std::unique_ptr<host::RobotDriverInterface> driver;
      std::unique_ptr<host::GraspPlannerInterface> planner;
      std::unique_ptr<host::BarcodeReaderInterface> reader;
      std::vector<LoadedPlugin> loaded;
      std::string error;
      const auto& c = l->config;
      // One arena per lane: the isolated planner and reader read the isolated
      // driver's frames and images where the driver's worker wrote them.
      std::shared_ptr<host::SharedArena> arena;
      // Each role on its own so one bad plugin is reported by name and the
      // others still show as loaded.
      auto load = [&](const PluginChoice& choice, checkout_plugin_kind kind, auto& out) {
        using Interface = typename std::remove_reference_t<decltype(out)>::element_type;
        try {
          if (!choice.isolated) {
            auto lib = host.load(choice.name, kind);
            if constexpr (std::is_same_v<Interface, host::RobotDriverInterface>)
              out = std::make_unique<host::RobotDriver>(lib, choice.config.dump());
            else if constexpr (std::is_same_v<Interface, host::GraspPlannerInterface>)
              out = std::make_unique<host::GraspPlanner>(lib, choice.config.dump());
            else
              out = std::make_unique<host::BarcodeReader>(lib, choice.config.dump());
            loaded.push_back(describe(lib));
            return;
          }
          if (!arena) arena = std::make_shared<host::SharedArena>();
          host::IsolationOptions o{options_.plugin_worker, choice.timeout_ms,
                                   choice.default_timeout_ms, arena};
          const auto path = host.find(choice.name, kind);
          auto adopt = [&](auto p) {
            loaded.push_back(LoadedPlugin{p->name(), std::string(host::kind_name(kind)),
                                          p->version(), p->library().string(), "", true,
                                          "isolated"});
            out = std::move(p);
          };
          const std::string cfg = choice.config.dump();
          if constexpr (std::is_same_v<Interface, host::RobotDriverInterface>)
            adopt(std::make_unique<host::IsolatedRobotDriver>(path, cfg, o));
          else if constexpr (std::is_same_v<Interface, host::GraspPlannerInterface>)
            adopt(std::make_unique<host::IsolatedGraspPlanner>(path, cfg, o));
          else
            adopt(std::make_unique<host::IsolatedBarcodeReader>(path, cfg, o));
        } catch (const std::exception& e) {
          loaded.push_back(LoadedPlugin{choice.name, std::string(host::kind_name(kind)), "", "",
                                        e.what(), false,
                                        choice.isolated ? "isolated" : "in_process"});
          if (error.empty()) error = e.what();
        }
      };
      load(c.robot_driver, CHECKOUT_KIND_ROBOT_DRIVER, driver);
      load(c.grasp_planner, CHECKOUT_KIND_GRASP_PLANNER, planner);
      load(c.barcode_reader, CHECKOUT_KIND_BARCODE_READER, reader);
      {
        std::lock_guard g(l->mu);
        l->plugins = loaded;
        for (host::Interruptible* p :
             std::initializer_list<host::Interruptible*>{driver.get(), planner.get(), reader.get()})
          if (p) l->live.push_back(p);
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
          {
            // Back from a call the watchdog gave up on: the checkout is closed
            // already and the lane is no longer this thread's.
            std::lock_guard g(l->mu);
            if (l->abandoned) break;
          }
          log_error("lane " + l->config.name + ": checkout " + id + " failed: " + e.what());
          try {
            journal_.failure(id, "runner_error", e.what(), true);
            journal_.state(id, "aborted", e.what());
          } catch (const std::exception& e2) {
            // Most likely the ledger cannot be written: close it once it can.
            log_error("lane " + l->config.name + ": cannot record the end of checkout " + id + ": " + e2.what());
            close_later(id, std::string("the runner failed: ") + e.what());
          }
        }
        std::lock_guard g(l->mu);
        if (l->abandoned) break;
        l->stop_asked.reset();
        l->interrupted = false;
        l->current.reset();
        l->control.reset();
        l->state = "idle";
        l->message = end_state == "completed" ? "" : "last checkout ended " + end_state;
        l->cv.notify_all();
      }
      std::lock_guard g(l->mu);
      l->live.clear();  // the plugins die with this thread's locals
      l->finished = true;
      l->cv.notify_all();
    });
    lanes_.push_back(std::move(lane));
  }
  // Plugins load in parallel, but the manager is only usable once every lane knows
  // whether it is in service.
  for (auto& l : lanes_) {
    std::unique_lock g(l->mu);
    l->cv.wait(g, [&] { return l->state != "starting"; });
  }
  watchdog_ = std::thread([this] { watch(); });
}

LaneManager::~LaneManager() { shutdown(); }

void LaneManager::log_error(const std::string& message) const {
  if (options_.log_error) options_.log_error(message);
  else std::cerr << "error lanes: " << message << std::endl;
}

void LaneManager::shutdown() {
  std::lock_guard once(shutdown_mu_);
  const auto now = std::chrono::steady_clock::now();
  for (auto& l : lanes_) {
    std::lock_guard g(l->mu);
    l->stop = true;
    if (l->control) {
      l->control->request_shutdown();
      if (!l->stop_asked) l->stop_asked = now;
    }
    l->cv.notify_all();
  }
  for (auto& l : lanes_) {
    if (!l->thread.joinable()) continue;
    std::string hung;
    {
      std::unique_lock g(l->mu);
      const auto deadline = l->stop_asked.value_or(now) + options_.stop_grace;
      auto back = [&] { return l->finished || l->abandoned; };
      l->cv.wait_until(g, deadline, back);
      if (!back() && interrupt(*l, true))
        l->cv.wait_until(g, std::chrono::steady_clock::now() + options_.stop_grace, back);
      if (!back()) hung = abandon(*l, true);
    }
    if (!hung.empty()) close_abandoned(l->config.name, hung, true);
    // Not abandoned means finished (the wait above), so join returns at once.
    bool abandoned = false;
    {
      std::lock_guard g(l->mu);
      abandoned = l->abandoned;
    }
    if (abandoned) l->thread.detach();
    else l->thread.join();
  }
  {
    std::lock_guard g(watch_mu_);
    watch_stop_ = true;
    watch_cv_.notify_all();
  }
  if (watchdog_.joinable()) watchdog_.join();
}

bool LaneManager::interrupt(Lane& l, bool shutdown) {
  if (l.interrupted) return false;
  const std::string why =
      std::string(shutdown ? "checkoutd shut down" : "the checkout was canceled") +
      " and the call did not return within " + std::to_string(options_.stop_grace.count()) + " ms";
  bool any = false;
  for (host::Interruptible* p : l.live) any = p->interrupt(why) || any;
  if (!any) return false;
  l.interrupted = true;
  l.stop_asked = std::chrono::steady_clock::now();
  log_error("lane " + l.config.name + ": killed its plugin workers: " + why);
  return true;
}

std::string LaneManager::abandon(Lane& l, bool shutdown) {
  const std::string id = l.current.value_or("");
  l.abandoned = true;
  l.state = "fault";
  l.message = "a plugin call did not return within " + std::to_string(options_.stop_grace.count()) + " ms of the " +
              (shutdown ? "shutdown" : "cancel") + "; the lane is out of service until checkoutd restarts";
  if (l.control) l.control->request_shutdown();
  l.current.reset();
  l.control.reset();
  l.cv.notify_all();
  log_error("lane " + l.config.name + ": " + l.message + (id.empty() ? "" : " (checkout " + id + ")"));
  return id;
}

void LaneManager::close_abandoned(const std::string& lane, const std::string& id, bool shutdown) {
  if (id.empty()) return;
  const std::string reason = std::string("a plugin call hung; ") + (shutdown ? "checkoutd stopped" : "canceled") +
                             " without reaching a safe point: the item may still be in the gripper";
  try {
    journal_.failure(id, "plugin_hung",
                     "lane " + lane + ": a plugin call did not return within " +
                         std::to_string(options_.stop_grace.count()) + " ms; abandoned, check the lane",
                     true);
    journal_.state(id, "aborted", reason);
  } catch (const std::exception& e) {
    log_error("lane " + lane + ": cannot record the end of checkout " + id + ": " + e.what());
    close_later(id, reason);
  }
}

void LaneManager::close_later(const std::string& id, const std::string& reason) {
  std::lock_guard g(pending_mu_);
  pending_.emplace(id, reason);
}

std::size_t LaneManager::pending_closes() const {
  std::lock_guard g(pending_mu_);
  return pending_.size();
}

bool LaneManager::any_abandoned() const {
  for (const auto& l : lanes_) {
    std::lock_guard g(l->mu);
    if (l->abandoned) return true;
  }
  return false;
}

void LaneManager::retry_closes() {
  std::map<std::string, std::string> todo;
  {
    std::lock_guard g(pending_mu_);
    todo = pending_;
  }
  for (const auto& [id, why] : todo) {
    try {
      const auto c = ledger_.checkout(id);
      if (c && !ledger::is_terminal_state(c->state)) {
        journal_.failure(id, "aborted", why + "; closed once the ledger took writes again", false);
        journal_.state(id, "aborted", why);
      }
      std::lock_guard g(pending_mu_);
      pending_.erase(id);
    } catch (const std::exception&) {
      return;  // still failing: the next round tries again
    }
  }
}

void LaneManager::watch() {
  auto last_retry = std::chrono::steady_clock::now();
  std::unique_lock w(watch_mu_);
  while (!watch_stop_) {
    watch_cv_.wait_for(w, options_.watch_period);
    if (watch_stop_) break;
    w.unlock();
    const auto now = std::chrono::steady_clock::now();
    for (auto& l : lanes_) {
      std::string hung;
      bool by_shutdown = false;
      {
        std::lock_guard g(l->mu);
        if (l->current && l->stop_asked && !l->abandoned && now - *l->stop_asked >= options_.stop_grace) {
          by_shutdown = l->control && l->control->shutdown_requested();
          if (!interrupt(*l, by_shutdown)) hung = abandon(*l, by_shutdown);
        }
      }
      if (!hung.empty()) close_abandoned(l->config.name, hung, by_shutdown);
    }
    if (now - last_retry >= options_.retry_period) {
      last_retry = now;
      retry_closes();
    }
    w.lock();
  }
}

std::vector<std::string> LaneManager::recover_interrupted() {
  std::vector<std::string> ids;
  for (const auto& c : ledger_.unfinished_checkouts()) {
    const std::string reason = "interrupted: checkoutd stopped while it ran";
    try {
      journal_.failure(c.id, "aborted", "checkoutd stopped while this checkout was " + c.state +
                                            "; the items recorded before are kept", false);
      journal_.state(c.id, "aborted", reason);
      ids.push_back(c.id);
    } catch (const ledger::LedgerError& e) {
      log_error("cannot close interrupted checkout " + c.id + ": " + e.what() + "; retrying while checkoutd runs");
      close_later(c.id, reason);
    }
  }
  return ids;
}

StartOutcome LaneManager::start(const std::string& lane_name, const nlohmann::json& request,
                                const std::string& key, const std::string& request_hash,
                                const std::string& principal) {
  std::lock_guard start_lock(start_mu_);
  if (!key.empty()) {
    if (auto rec = ledger_.find_idempotency_key(principal, key)) {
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
                                                 request_hash, principal);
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
      try {
        if (!l->control->cancel_requested()) {
          journal_.event(id, "cancel.requested", {{"by", by}});
          if (c->state != "needs_attention") journal_.state(id, "canceling");
        }
      } catch (const ledger::LedgerError&) {
        // It finished meanwhile (a finished checkout takes no events), or the ledger failed.
        if (const auto now = ledger_.checkout(id); now && ledger::is_terminal_state(now->state))
          return CancelOutcome::already_final;
        throw;
      }
      l->control->request_cancel();
      if (!l->stop_asked) l->stop_asked = std::chrono::steady_clock::now();
      return CancelOutcome::accepted;
    }
  }
  // Not running anywhere (its lane was abandoned, or vanished from the config): close it now.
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
      for (const auto& o : out)
        seen = seen || (o.name == p.name && o.kind == p.kind && o.process == p.process);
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
