#ifndef CHECKOUT_ROBOT_SIM_SIM_ROBOT_H_
#define CHECKOUT_ROBOT_SIM_SIM_ROBOT_H_

#include <bit>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "color_camera.h"
#include "depth_camera.h"
#include "judge.h"
#include "scene.h"
#include "sustained.h"
#include "world.h"

namespace checkout::robot_sim {

/// Same numbering as checkout_grasp_result in plugin.h.
enum class GraspResult { kHeld = 0, kMissed = 1, kSlipped = 2, kTwoItems = 3, kCollision = 4 };
const char* to_string(GraspResult r);

struct Outcome {
  GraspResult result = GraspResult::kHeld;
  std::string message;
};

/// A grasp to execute: the gripper frame (x approach, y closing) at the midpoint of
/// the two contacts, in the base frame.
struct GraspCommand {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double spread = 0.05;       ///< distance between the contacts
  double grasp_depth = 0.02;  ///< slice of the item toward the palm
};

/// A push (checkout_push in plugin.h): fingertips down at `start` (base frame,
/// z = height above the table), along the horizontal unit `direction` by
/// `distance`, then up and home.
struct PushCommand {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double distance = 0.1;
};

/// What the gripper's and wrist's sensors measured in the last motion operation
/// (checkout_gripper_signals in plugin.h, same meaning and units). Pad 0 is the
/// finger on the gripper frame's -y side (a grasp's contact[0]), pad 1 on +y.
struct GripperSignals {
  double opening = 0, opening_min = 0;              ///< pad gap, m
  double effort = 0, effort_min = 0;                ///< finger actuator force, N per finger
  double pad[2]{};                                  ///< normal force on each pad's inner face, N
  /// The lowest each pad's force stayed for 10 ms (Sustained) since the operation
  /// began holding, N.
  double pad_min[2]{};
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();  ///< contact force on the hand, base frame, N
  double wrist_max = 0;       ///< largest sustained |wrist| during the tracked motion, N
  bool motion_fault = false;  ///< the driver stopped the motion itself
  std::string motion_fault_message;
};

/// The simulator's true state, for judging outcomes in experiments; never for the
/// runner (the plugin ABI carries it only in status_json, and not at all with
/// hide_truth).
struct SimTruth {
  GraspResult last_result =
      GraspResult::kHeld;    ///< truth verdict of the last execute_grasp / lift / present
  std::string last_message;  ///< what really happened, naming items
  std::string held;          ///< name of the item pinched between the pads, or ""
  std::vector<std::string> on_table, bagged, lost;
};

struct SimConfig {
  double grip_force_n = 40.0;  ///< finger force limit
  bool depth_noise = true;
  bool color_noise = true;
  /// The colour camera hands out only the region with the item and hand in it
  /// (ColorCameraModel::crop).
  bool color_crop = false;
  uint64_t noise_seed = 7;
  std::string items_path;      ///< empty = Catalogue::default_path()
  double contact_scale = 1.0;  ///< times the calibrated torsional/rolling friction (sensitivity runs)
  /// Head depth camera position and aim (the paper-method study moves it).
  Eigen::Vector3d head_camera = layout::kHeadCamera, head_look_at = layout::kHeadLookAt;
  /// The plugin hides every piece of simulator truth: outcomes are
  /// CHECKOUT_GRASP_UNJUDGED with no item names, status_json has no item lists,
  /// table_empty is unsupported. The physics is the same either way.
  bool hide_truth = false;
  /// Parses {"grip_force_n", "depth_noise", "color_noise", "color_crop", "noise_seed", "items",
  /// "hide_truth", "contact_scale", "head_camera": [x, y, z], "head_look_at": [x, y, z]}.
  /// @throws std::invalid_argument naming the bad field.
  static SimConfig parse(const std::string& json);
};

/// The simulated robot: owns the scene's World and the two cameras and runs every
/// motion through the physics. Not thread-safe (one caller at a time).
class SimRobot {
 public:
  /// @throws std::runtime_error when the catalogue cannot be read.
  explicit SimRobot(const SimConfig& config);
  SimRobot(const SimConfig& config, std::shared_ptr<const Catalogue> catalogue);

  /// Builds and settles a new scene. @throws std::invalid_argument on a bad spec.
  void reset_scene(const SceneSpec& spec);
  /// Hand out of view, then one depth frame of the table.
  void capture(DepthImage* out);
  /// Pre-grasp, approach along the approach axis, close with limited force.
  Outcome execute_grasp(const GraspCommand& grasp);
  /// Lifts 20 cm, holds 1 s, and reports what came up.
  Outcome lift();
  /// Brings the held item before the colour camera at a wrist roll. `presentation`
  /// (checkout_presentation): 0 fingers down; 1 (flipped) the fingertips toward the
  /// camera, to show the faces hidden at the first grasp; 2 (tilted) halfway, the
  /// fingers 45 deg down from the camera's axis.
  /// @throws sdk::InvalidInput for another presentation or a wrist angle not finite.
  Outcome present(double wrist_angle, int presentation, ColorImage* image);
  /// Puts the held item back on the table, opens and retracts: turned 90 deg
  /// about the closing axis, or rolled 45 deg about the pads' width axis when it
  /// was held about as high as it is wide (a lying cylinder; see place_back).
  Outcome place_back();
  /// Nudges items apart with the empty hand, fingers closed (sim_robot_push.cc).
  /// Stops at 30 N on the hand (15 N on the way down) and says so in the signals.
  /// @throws sdk::InvalidInput with an item in the hand or a malformed push.
  Outcome push(const PushCommand& p);
  /// Drops the held item into the bag. @throws sdk::Fault when the hand is empty.
  void drop_in_bag();
  /// Truth, for experiments: no item left on the table (held items count as not
  /// on the table).
  bool table_empty() const;
  /// What the sensors measured in the last motion operation.
  const GripperSignals& signals() const { return signals_; }
  /// The true state and the true verdict of the last grasp step, for judging.
  SimTruth truth() const;
  bool hides_truth() const { return config_.hide_truth; }
  std::string status_json() const;

  World& world() { return *world_; }
  const Catalogue& catalogue() const { return *catalogue_; }
  int held_item() const { return held_; }
  /// The item held, or else the one the last grasp closed on (before lift decides), or -1.
  int item_at_hand() const {
    return held_ >= 0 ? held_ : grasped_mask_ ? std::countr_zero(grasped_mask_) : -1;
  }
  const std::optional<std::string>& fault() const { return fault_; }
  double sim_time() const { return sim_time_ + (world_ ? world_->time() : 0); }
  const DepthCamera& depth_camera() const { return depth_; }
  const ColorCamera& color_camera() const { return color_; }
  /// Grip force for the next grasps (the Coulomb test sweeps it).
  void set_grip_force(double newtons);
  /// Holds what is in the hand with `newtons` per finger, at most the grasp's
  /// force, until the fingers next open (ABI 1.4 set_grip_force); the fingers'
  /// servo settles for 0.1 s. Returns the force it holds with.
  /// @throws sdk::InvalidInput when newtons is not finite and > 0.
  double hold_with(double newtons);
  /// Called by the plugin after every motion operation `op`, also one that threw.
  /// The table ends at its edges (its collider is an infinite plane, for MuJoCo
  /// 2.2.2's sake): an item past them, not in the hand, falls to the floor
  /// (parked). Then, truth for experiments: items that left the table (parked,
  /// not bagged) since the last call are logged against `op`, as held
  /// (`held_before`, the item_at_hand when `op` began) or not (a neighbour knocked
  /// off or carried along).
  void end_motion(const std::string& op, int held_before) noexcept;
  /// The log half of end_motion alone: what a settle parked is logged against `op`.
  void note_gone(const std::string& op, int held_before) noexcept;
  /// Item i lies on the table: not parked, not in the hand.
  bool on_table(int i) const;

 private:
  void move_hand(const Eigen::Isometry3d& target, double speed, double max_force_n, bool* blocked);
  /// Moves toward `target` until the wrist force along +z rises `rise_n` above its
  /// value at the start (what is carried touched down), a force-guarded move.
  /// @returns true when it stopped on contact.
  bool descend_until_contact(const Eigen::Isometry3d& target, double speed, double rise_n);
  /// Steps the physics `n` times, sampling the sensors after each step.
  void run(int n);
  /// Starts the signals of a new operation; `hold` tracks opening, effort and pad
  /// minima (the fingers are closed on something).
  void begin_signals(bool hold);
  void sample_signals();
  /// Samples the signals and restarts the opening, effort and pad minima from them.
  void restart_minima();
  /// Records the outcome for truth() and returns it.
  Outcome judged(Outcome o);
  void go_home();
  /// @throws sdk::Fault (and records it) once MuJoCo flagged the state unstable.
  void check_stable(const char* op);
  void open_gripper(double gap);
  int find_held(unsigned* in_hand) const;

  SimConfig config_;
  std::shared_ptr<const Catalogue> catalogue_;
  std::unique_ptr<World> world_;
  SceneSpec spec_;
  DepthCamera depth_;
  ColorCamera color_;
  NoiseRng noise_rng_;  ///< the depth camera's noise, drawn in sequence
  NoiseKey color_noise_;  ///< the colour frames' noise key: the scene's, and the frame number
  int held_ = -1;
  unsigned grasped_mask_ = 0;
  Eigen::Vector3d grasp_xy_ =
      Eigen::Vector3d::Zero();  ///< the executed grasp's contact midpoint, base frame
  /// Where the grasp put the item in the hand, by the grasp itself: the planned
  /// contact midpoint in the hand frame, as executed (no item pose involved).
  Eigen::Vector3d grip_in_hand_ = Eigen::Vector3d(layout::kPadLength - 0.005, 0, 0);
  double grip_spread_ = 0.05;
  bool rolled_last_ = false;  ///< the last place-back rolled (since a scene or a bag)
  GripperSignals signals_;
  bool track_hold_ = false, track_wrist_ = false;
  Sustained wrist_window_, pad_window_[2];
  /// While holding: the lowest the weaker pad's force stayed for 10 ms since
  /// begin_signals (a grip lost for good stays low; one step of contact dropout
  /// in MuJoCo's solver is not a lost grip).
  Sustained grip_window_;
  double grip_low_ = std::numeric_limits<double>::infinity();
  Outcome last_truth_;
  Eigen::Vector3d grasp_approach_ = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d grasp_closing_ = Eigen::Vector3d::UnitY();  ///< the executed grasp's closing axis
  double sim_time_ = 0;
  int bagged_ = 0, lost_ = 0;
  std::vector<std::string> bagged_names_, lost_names_;
  struct Gone {
    std::string op, item;
    bool held;
  };
  std::vector<Gone> gone_log_;  ///< what left the table, in order (note_gone)
  std::vector<char> gone_;      ///< per item: parked already accounted for (table, bag)
  std::optional<std::string> fault_;
  std::string block_reason_;
  LiftVerdict truth_;  ///< the judge's verdict on the last lift (experiments only)
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_SIM_ROBOT_H_
