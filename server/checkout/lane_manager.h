// Lanes: one robot, one runner thread and one checkout at a time each.
#ifndef CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_
#define CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_

#include <memory>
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
};

struct StartOutcome {
  enum class Kind { created, replayed, key_mismatch, lane_busy, unknown_lane, lane_out_of_service };
  Kind kind = Kind::created;
  std::string checkout_id;  ///< created, replayed; for lane_busy the checkout in the lane
  std::string message;
};

enum class CancelOutcome { accepted, already_final, not_found };

/// Owns the lanes. Thread-safe: the HTTP handlers call it from several threads.
class LaneManager {
 public:
  /// Loads each lane's plugins on its own thread; a lane whose plugins fail to
  /// load or create is in `fault` with the plugin host's message and refuses
  /// checkouts, while the other lanes and the server go on.
  LaneManager(ledger::Ledger& ledger, EventBus& bus, const host::PluginHost& host,
              std::vector<LaneConfig> lanes, RunnerConfig runner);
  /// Requests shutdown and joins every lane (current checkouts end aborted at
  /// their next safe point).
  ~LaneManager();

  /// Closes every checkout left unfinished by a crash as `aborted`, keeping its
  /// items. Call once at start-up, before start(). Returns the ids closed.
  std::vector<std::string> recover_interrupted();

  /// Idempotency-Key rules (key may be empty = none): a known key with the same
  /// request_hash replays its checkout, with another hash is key_mismatch. Then
  /// the lane must exist, be in service and be idle.
  StartOutcome start(const std::string& lane, const nlohmann::json& request, const std::string& idempotency_key,
                     const std::string& request_hash);
  /// `by` (the token's name) goes into the ledger with the request.
  CancelOutcome cancel(const std::string& checkout_id, const std::string& by = "");
  /// A person (`by`) fixed what needed attention; false if that checkout is not waiting.
  bool resume(const std::string& checkout_id, const std::string& by = "");

  std::vector<LaneStatus> lanes() const;
  std::vector<LoadedPlugin> plugins() const;
  /// Blocks until the lane has no checkout (tests and experiments).
  void wait_idle(const std::string& lane) const;
  void shutdown();

 private:
  struct Lane;
  ledger::Ledger& ledger_;
  EventBus& bus_;
  Journal journal_;
  std::mutex start_mu_;  // one start at a time: makes key and lane checks atomic
  std::vector<std::unique_ptr<Lane>> lanes_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_LANE_MANAGER_H_
