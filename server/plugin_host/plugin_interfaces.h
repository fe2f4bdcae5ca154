// What the runner needs of each plugin kind, whether the plugin runs in this
// process (plugin_host.h) or in a checkout-plugin-worker child (isolated_plugins.h).
#ifndef CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_INTERFACES_H_
#define CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_INTERFACES_H_

#include <stdexcept>
#include <string>
#include <vector>

#include "checkout/plugin.h"

namespace checkout::host {

/// A plugin could not be loaded, created or called. what() names the file or
/// plugin and what was wrong.
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @throws PluginError naming `driver` unless `presentation` is upright, flipped,
///   or tilted with `tilted` (a driver of ABI minor >= 3): an older driver would
///   take any nonzero value for the flip.
inline void require_presentation(int32_t presentation, bool tilted, const std::string& driver) {
  if (presentation == CHECKOUT_PRESENT_UPRIGHT || presentation == CHECKOUT_PRESENT_FLIPPED) return;
  if (presentation == CHECKOUT_PRESENT_TILTED && tilted) return;
  throw PluginError(driver + ".present: presentation " + std::to_string(presentation) +
                    (presentation == CHECKOUT_PRESENT_TILTED ? " (tilted) needs ABI 1.3" : " is unknown"));
}

/// Something that can stop a plugin call running on another thread (an isolated
/// plugin kills its worker). Thread-safe.
class Interruptible {
 public:
  virtual ~Interruptible() = default;
  /// Ends the call in progress, if any, which then throws naming `why`.
  /// Returns false when this plugin cannot be interrupted (it runs in process).
  virtual bool interrupt(const std::string& why) = 0;
};

/// A grasp planner as the runner uses it. Not thread-safe (one caller thread).
class GraspPlannerInterface : public Interruptible {
 public:
  /// The plugin's name (its descriptor's).
  virtual std::string plugin_name() const = 0;
  /// JSON of the plugin's last_report ("{}" when it has none).
  virtual std::string last_report() const = 0;
  /// Grasps best first, at most `max_grasps`. @throws PluginError on a plugin error.
  virtual std::vector<checkout_grasp> plan(const checkout_depth_frame& frame,
                                           uint32_t max_grasps = 16) = 0;
  bool interrupt(const std::string&) override { return false; }
};

/// A barcode reader as the runner uses it. Not thread-safe (one caller thread).
class BarcodeReaderInterface : public Interruptible {
 public:
  virtual std::string plugin_name() const = 0;
  virtual std::string last_report() const = 0;
  /// Every candidate with its verdict. @throws PluginError on a plugin error.
  virtual std::vector<checkout_barcode> read(const checkout_color_image& image) = 0;
  bool interrupt(const std::string&) override { return false; }
};

/// A robot driver as the runner uses it. Every motion throws PluginError on a
/// driver error; a robot fault (CHECKOUT_ERR_FAULT, or an isolated driver that
/// crashed, hung or answered garbage: its state is then unknown) is a
/// DriverFault. Not thread-safe (one caller thread).
class RobotDriverInterface : public Interruptible {
 public:
  class DriverFault : public PluginError {
   public:
    using PluginError::PluginError;
  };

  virtual std::string plugin_name() const = 0;
  virtual std::string last_report() const = 0;
  /// The frame's buffers are the driver's, valid until the next capture.
  virtual checkout_depth_frame capture_scene() = 0;
  virtual checkout_grasp_outcome execute_grasp(const checkout_grasp& grasp) = 0;
  virtual checkout_grasp_outcome lift() = 0;
  /// Image valid until the next present; `held` is the slip check. `presentation`
  /// is a checkout_presentation (0 upright, 1 flipped; 2 tilted when
  /// has_tilted_present()).
  /// @throws PluginError for a tilted present the driver does not offer.
  virtual checkout_color_image present(double wrist_angle, int32_t presentation,
                                       checkout_grasp_outcome* held) = 0;
  virtual checkout_grasp_outcome place_back() = 0;
  virtual void drop_in_bag() = 0;
  /// Deprecated (ABI 1.1): the driver's own knowledge of the table, for
  /// experiments only; the runner decides "table clear" from the depth frame.
  virtual bool table_empty() = 0;
  /// True when the plugin (ABI minor >= 1) reports gripper signals.
  virtual bool has_gripper_signals() const = 0;
  /// What the gripper and wrist sensors measured in the last motion.
  /// @throws PluginError when the driver does not report them or fails.
  virtual checkout_gripper_signals gripper_signals() = 0;
  virtual void reset_scene(const std::string& scene_json) = 0;
  virtual std::string status_json() = 0;
  /// True when the plugin (ABI minor >= 2) offers push.
  virtual bool has_push() const { return false; }
  /// True when the plugin (ABI minor >= 3) knows CHECKOUT_PRESENT_TILTED.
  virtual bool has_tilted_present() const { return false; }
  /// A push with the empty hand (checkout_push in plugin.h).
  /// @throws PluginError when the driver does not offer it or refuses the push;
  ///   DriverFault on a robot fault.
  virtual void push(const checkout_push& push) {
    (void)push;
    throw PluginError(plugin_name() + ".push: not provided by this driver");
  }
  /// True when the plugin (ABI minor >= 4) offers set_grip_force.
  virtual bool has_set_grip_force() const { return false; }
  /// Hold the item in the hand with `newtons` per finger until the fingers open.
  /// @returns the force the driver holds with (it clamps to its fingers' range).
  /// @throws PluginError when the driver does not offer it or refuses the force;
  ///   DriverFault on a robot fault.
  virtual double set_grip_force(double newtons) {
    (void)newtons;
    throw PluginError(plugin_name() + ".set_grip_force: not provided by this driver");
  }
  bool interrupt(const std::string&) override { return false; }
};

}  // namespace checkout::host

#endif  // CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_INTERFACES_H_
