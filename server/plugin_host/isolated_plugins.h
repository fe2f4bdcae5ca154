// Plugins in their own processes (checkout-plugin-worker), behind the same
// interfaces the runner uses for in-process ones. Every call has a deadline;
// a worker that crashes, hangs past it, or answers something that fails
// validation (a count over the capacity, NaN, text that is not UTF-8) is killed
// and the call throws PluginError (a DriverFault for a robot driver, whose state
// is then unknown) naming the plugin, the operation and the cause. The next
// call starts a fresh worker (create() with the same config).
#ifndef CHECKOUT_SERVER_PLUGIN_HOST_ISOLATED_PLUGINS_H_
#define CHECKOUT_SERVER_PLUGIN_HOST_ISOLATED_PLUGINS_H_

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "plugin_host/plugin_interfaces.h"
#include "plugin_host/worker_process.h"

namespace checkout::host {

/// How an isolated plugin runs.
struct IsolationOptions {
  /// checkout-plugin-worker; empty = default_worker_path().
  std::string worker;
  /// Deadline per operation ("create", "capture_scene", "execute_grasp", "plan",
  /// "read", ...) in ms; operations not named get default_timeout_ms.
  std::map<std::string, int> timeout_ms;
  int default_timeout_ms = 30000;
  /// Frames and images go through this arena; share one between the plugins of
  /// a lane and the planner and reader take the driver's frames without a copy.
  /// Null: the plugin makes its own (inputs are then copied into it).
  std::shared_ptr<SharedArena> arena;

  /// The deadline of `op` (timeout_ms[op], else default_timeout_ms, else 60000
  /// for create).
  int timeout_for(const std::string& op) const;
};

/// What every isolated plugin shares: the worker, its restarts, the deadline.
class IsolatedPlugin {
 public:
  /// Starts the worker and creates the instance with `config_json`.
  /// @throws PluginError naming the library when the worker cannot start, the
  ///   library is refused, or create fails.
  IsolatedPlugin(const std::filesystem::path& library, checkout_plugin_kind kind,
                 std::string config_json, IsolationOptions options);
  virtual ~IsolatedPlugin();
  IsolatedPlugin(const IsolatedPlugin&) = delete;
  IsolatedPlugin& operator=(const IsolatedPlugin&) = delete;

  const std::string& name() const { return name_; }
  const std::string& version() const { return version_; }
  const std::filesystem::path& library() const { return library_; }
  /// Workers started so far (1 + restarts).
  int starts() const { return starts_; }
  /// The current worker's pid, -1 when none runs (after a failure).
  pid_t worker_pid() const;
  /// Kills the worker; a call in progress throws naming `why`. Thread-safe.
  bool kill_worker(const std::string& why);

 protected:
  /// A reply whose header said ok; `in` is positioned after the strings.
  struct Answer {
    std::vector<char> buffer;
    wire::Reader in{nullptr, 0};
  };
  /// Runs `op` (starting a worker first if the last one died). On a plugin
  /// status, raises via fail(); on a worker failure or a garbage outcome, kills
  /// the worker and raises via fail(..., true).
  Answer call(wire::Op op, wire::Writer& request);
  wire::Writer request(wire::Op op);
  /// Kills the worker after a reply that fails validation and raises.
  [[noreturn]] void garbage(wire::Op op, const std::string& what);
  /// Throws the kind's error: `broken` = the worker failed (a robot driver's
  /// state is then unknown: DriverFault), `fault` = the plugin said
  /// CHECKOUT_ERR_FAULT.
  [[noreturn]] virtual void fail(const std::string& message, bool broken, bool fault) const;
  SharedArena& arena() const { return *options_.arena; }
  std::string last_report_ = "{}";
  bool has_gripper_signals_ = false;
  bool has_push_ = false;  ///< the driver's ABI minor >= 2 and it offers push
  bool has_set_grip_force_ = false;  ///< ABI minor >= 4 and it offers set_grip_force
  uint32_t abi_minor_ = 0;  ///< the plugin's, as its worker reported it

 private:
  void start();
  std::filesystem::path library_;
  checkout_plugin_kind kind_;
  std::string config_;
  IsolationOptions options_;
  std::string name_, version_;
  int starts_ = 0;
  mutable std::mutex mu_;  // worker_ against kill_worker from other threads
  std::unique_ptr<WorkerProcess> worker_;
};

/// A grasp planner in a worker process.
class IsolatedGraspPlanner : public IsolatedPlugin, public GraspPlannerInterface {
 public:
  IsolatedGraspPlanner(const std::filesystem::path& library, const std::string& config_json,
                       IsolationOptions options);
  std::string plugin_name() const override { return name(); }
  std::string last_report() const override { return last_report_; }
  /// A frame that lies in the arena (an isolated driver's) is passed as is,
  /// anything else is copied into the arena first.
  std::vector<checkout_grasp> plan(const checkout_depth_frame& frame,
                                   uint32_t max_grasps = 16) override;
  bool interrupt(const std::string& why) override { return kill_worker(why); }
};

/// A barcode reader in a worker process.
class IsolatedBarcodeReader : public IsolatedPlugin, public BarcodeReaderInterface {
 public:
  IsolatedBarcodeReader(const std::filesystem::path& library, const std::string& config_json,
                        IsolationOptions options);
  std::string plugin_name() const override { return name(); }
  std::string last_report() const override { return last_report_; }
  std::vector<checkout_barcode> read(const checkout_color_image& image) override;
  bool interrupt(const std::string& why) override { return kill_worker(why); }
};

/// A robot driver in a worker process. A fresh worker after a failure is a
/// fresh driver instance (a real driver homes in create; a simulator starts
/// from its config's scene, not the last reset_scene).
class IsolatedRobotDriver : public IsolatedPlugin, public RobotDriverInterface {
 public:
  IsolatedRobotDriver(const std::filesystem::path& library, const std::string& config_json,
                      IsolationOptions options);
  std::string plugin_name() const override { return name(); }
  std::string last_report() const override { return last_report_; }
  /// The frame lies in the arena, valid until the next capture.
  checkout_depth_frame capture_scene() override;
  checkout_grasp_outcome execute_grasp(const checkout_grasp& grasp) override;
  checkout_grasp_outcome lift() override;
  checkout_color_image present(double wrist_angle, int32_t presentation,
                               checkout_grasp_outcome* held) override;
  checkout_grasp_outcome place_back() override;
  void drop_in_bag() override;
  bool table_empty() override;
  bool has_gripper_signals() const override { return has_gripper_signals_; }
  checkout_gripper_signals gripper_signals() override;
  void reset_scene(const std::string& scene_json) override;
  std::string status_json() override;
  bool has_push() const override { return has_push_; }
  bool has_tilted_present() const override { return abi_minor_ >= 3; }
  void push(const checkout_push& push) override;
  bool has_set_grip_force() const override { return has_set_grip_force_; }
  double set_grip_force(double newtons) override;
  bool interrupt(const std::string& why) override { return kill_worker(why); }

 private:
  [[noreturn]] void fail(const std::string& message, bool broken, bool fault) const override;
  checkout_grasp_outcome outcome_of(wire::Op op, Answer& a);
};

}  // namespace checkout::host

#endif  // CHECKOUT_SERVER_PLUGIN_HOST_ISOLATED_PLUGINS_H_
