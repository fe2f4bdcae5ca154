// Lanes: one robot, one runner thread and one checkout at a time each.
#ifndef CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_
#define CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <thread>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "checkout/checkout_runner.h"
#include "checkout/event_bus.h"
#include "ledger/ledger.h"
#include "plugin_host/plugin_host.h"

namespace checkout::runner {

/// Which plugin to load for a role, and the JSON settings its create() gets.
struct PluginChoice {
  std::string name;
  nlohmann::json config = nlohmann::json::object();
  /// Run it in a checkout-plugin-worker process (isolated_plugins.h) rather
  /// than in checkoutd (config plugins.<role>.process: "isolated" | "in_process").
  bool isolated = false;
  /// Isolated only: deadline per operation in ms (config plugins.<role>.timeout_ms);
  /// operations not named get default_timeout_ms.
  std::map<std::string, int> timeout_ms = {};
  int default_timeout_ms = 30000;
};

struct LaneConfig {
  std::string name;
  PluginChoice robot_driver{"robot_sim"};
  PluginChoice grasp_planner{"grasp_klingbeil"};
  PluginChoice barcode_reader{"barcode_retail"};
};

struct LaneStatus {
  std::string name;
  std::string state;  ///< idle | busy | needs_attention | fault
  std::optional<std::string> current_checkout;
  std::string message;  ///< why it is in fault or needs_attention
};

/// A plugin as loaded for some lane (or why it did not load).
struct LoadedPlugin {
  std::string name, kind, version, file, error;
  bool loaded = false;
  /// Where its calls run: "in_process" or "isolated" (a checkout-plugin-worker).
  std::string process = "in_process";
};

struct StartOutcome {
  enum class Kind { created, replayed, key_mismatch, lane_busy, unknown_lane, lane_out_of_service };
  Kind kind = Kind::created;
  std::string checkout_id;  ///< created, replayed; for lane_busy the checkout in the lane
  std::string message;
};

enum class CancelOutcome { accepted, already_final, not_found };

/// How lanes bound what they wait for.
struct LaneOptions {
  /// A cancel or shutdown waits this long for the checkout to reach a safe point.
  /// Then the lane's isolated plugins' workers are killed, which ends the call
  /// the lane is in with a fault (the checkout then ends canceled or aborted and
  /// the lane stays in service), and the lane gets as long again. A lane still
  /// not back (an in-process call cannot be interrupted) is abandoned: the
  /// checkout ends aborted with a failure that needs a person (the item may be
  /// in the gripper), the lane goes to fault until checkoutd restarts, and
  /// shutdown stops waiting for it.
  std::chrono::milliseconds stop_grace{10000};
  /// How often the watchdog looks at the lanes.
  std::chrono::milliseconds watch_period{100};
  /// A checkout whose end could not be written (the ledger failed) is closed as
  /// aborted by the watchdog once the ledger takes writes again; tries this often.
  std::chrono::milliseconds retry_period{1000};
  /// checkout-plugin-worker for isolated plugins; empty = host::default_worker_path().
  std::string plugin_worker;
  /// One line for every error a lane cannot answer to anyone (default: stderr).
  std::function<void(const std::string&)> log_error;
};

/// Owns the lanes. Thread-safe: the HTTP handlers call it from several threads.
class LaneManager {
 public:
  /// Loads each lane's plugins on its own thread; a lane whose plugins fail to
  /// load or create is in `fault` with the plugin host's message and refuses
  /// checkouts, while the other lanes and the server go on.
  LaneManager(ledger::Ledger& ledger, EventBus& bus, const host::PluginHost& host,
              std::vector<LaneConfig> lanes, RunnerConfig runner, LaneOptions options = {});
  /// shutdown().
  ~LaneManager();

  /// Closes every checkout left unfinished by a crash as `aborted`, keeping its
  /// items. Call once at start-up, before start(). Returns the ids closed; one
  /// the ledger refuses to write (a full disk) is logged and closed later by the
  /// watchdog. @throws ledger::LedgerError when the ledger cannot be read.
  std::vector<std::string> recover_interrupted();

  /// Idempotency-Key rules (key may be empty = none): a known key with the same
  /// request_hash replays its checkout, with another hash is key_mismatch. Then
  /// the lane must exist, be in service and be idle.
  /// Keys are per `principal` (the token's name, recorded as who started it).
  StartOutcome start(const std::string& lane, const nlohmann::json& request, const std::string& idempotency_key,
                     const std::string& request_hash, const std::string& principal = "");
  /// `by` (the token's name) goes into the ledger with the request.
  CancelOutcome cancel(const std::string& checkout_id, const std::string& by = "");
  /// A person (`by`) fixed what needed attention; false if that checkout is not waiting.
  bool resume(const std::string& checkout_id, const std::string& by = "");

  std::vector<LaneStatus> lanes() const;
  std::vector<LoadedPlugin> plugins() const;
  /// Blocks until the lane has no checkout (tests and experiments).
  void wait_idle(const std::string& lane) const;
  /// Asks every running checkout to stop at its next safe point and joins the
  /// lanes; a lane not there within stop_grace is abandoned (see LaneOptions).
  /// Returns within about stop_grace. Idempotent.
  void shutdown();
  /// True once a lane was abandoned in a hung plugin call: its thread still runs,
  /// and the process should exit rather than unload anything.
  bool any_abandoned() const;
  /// Checkouts whose end could not be written yet (see LaneOptions::retry_period).
  std::size_t pending_closes() const;

 private:
  struct Lane;
  void log_error(const std::string& message) const;
  void watch();
  // Kills the lane's isolated workers, once per stop; true if any was. Lane locked.
  bool interrupt(Lane& l, bool shutdown);
  // Marks the lane abandoned and out of service; returns its checkout. Lane locked.
  std::string abandon(Lane& l, bool shutdown);
  void close_abandoned(const std::string& lane, const std::string& id, bool shutdown);
  void close_later(const std::string& id, const std::string& reason);
  void retry_closes();

  ledger::Ledger& ledger_;
  EventBus& bus_;
  Journal journal_;
  LaneOptions options_;
  std::mutex start_mu_;  // one start at a time: makes key and lane checks atomic
  // shared: an abandoned lane's thread keeps its Lane alive.
  std::vector<std::shared_ptr<Lane>> lanes_;
  mutable std::mutex pending_mu_;
  std::map<std::string, std::string> pending_;  // checkout -> why it is to be aborted
  std::mutex watch_mu_;
  std::condition_variable watch_cv_;
  bool watch_stop_ = false;
  std::thread watchdog_;
  std::mutex shutdown_mu_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_
