#ifndef CHECKOUT_ROBOT_SIM_WORLD_H_
#define CHECKOUT_ROBOT_SIM_WORLD_H_

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "catalogue.h"

namespace checkout::robot_sim {

/// Dimensions of the PR2-like gripper and the cell layout, in the robot base frame
/// (x forward, y left, z up, origin on the table surface).
namespace layout {
inline constexpr double kMaxOpening = 0.09;      ///< finger gap fully open
inline constexpr double kPadLength = 0.042;      ///< palm face to fingertip
inline constexpr double kPadWidth = 0.023;       ///< across the closing direction
inline constexpr double kPadThickness = 0.008;
inline constexpr double kTableX[2] = {0.10, 1.00};
inline constexpr double kTableY[2] = {-0.55, 0.55};
inline constexpr double kTableRollM = 1e-4;  ///< the table top's rolling resistance length
inline constexpr double kWorkX[2] = {0.45, 0.75};  ///< where scenes put items
inline constexpr double kWorkY[2] = {-0.16, 0.16};
inline const Eigen::Vector3d kHeadCamera{0.05, 0.0, 0.62};
inline const Eigen::Vector3d kHeadLookAt{0.62, 0.0, 0.0};
inline const Eigen::Vector3d kBagCentre{0.40, 0.72, 0.0};  ///< bag floor centre, beside the workspace, out of the head camera's view
/// Where the item is held for the colour camera: above the table's side of the
/// workspace, so that an item slipping from the hand there comes to rest where the
/// head camera sees it (from (0.40, -0.40, 0.40) items rolled out of its view, to
/// x 0.21-0.32, y -0.38..-0.47, and the runner had to ask a person).
inline const Eigen::Vector3d kPresentPoint{0.55, -0.30, 0.40};
inline constexpr double kPresentDistance = 0.22;  ///< colour camera to item centre
}  // namespace layout

/// Body and geom classes of the simulated cell.
/// kTable collides (a plane), kTableView is the finite table top the cameras see.
enum class Part { kNone, kTable, kTableView, kBag, kPalm, kPadLeft, kPadRight, kItem };

/// The MuJoCo model and state of one scene: table, bag, a free wrist (mocap + weld)
/// carrying a parallel gripper with force-limited fingers, and the scene's items.
/// Gravity on the hand is compensated through xfrc_applied (MuJoCo 2.2.2 has no gravcomp).
class World {
 public:
  /// Builds the MJCF for `items` (catalogue entries, one body each, one geom per
  /// part) and loads it. `contact_scale` multiplies the items' torsional and rolling
  /// friction (contact_model.h; 0.5 and 2 for the sensitivity runs).
  /// @throws std::runtime_error with MuJoCo's message when the model does not compile.
  /// @throws std::invalid_argument when contact_scale is not in (0, 10].
  World(const Catalogue& catalogue, const std::vector<int>& items, double contact_scale = 1.0);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// The generated MJCF text (for debugging and the README).
  static std::string mjcf(const Catalogue& catalogue, const std::vector<int>& items, double contact_scale = 1.0);

  /// Advances `n` steps of 2 ms with the finger servo and gravity compensation.
  void step(int n = 1);
  double time() const { return d_->time; }

  /// Finger command: gap to reach (0 = closed) and force limit per finger (N).
  void set_grip(double gap, double max_force);
  double gap() const;          ///< current finger gap, metres
  /// Sets the fingers to `gap` at once (used with teleport_hand before an approach).
  void set_gap_now(double gap);
  double grip_force() const { return max_force_; }

  /// Moves the wrist target (mocap); the hand follows through the weld.
  void set_hand_target(const Eigen::Isometry3d& pose);
  Eigen::Isometry3d hand_target() const;
  /// Puts hand and target at `pose` at rest, fingers kept where they are.
  void teleport_hand(const Eigen::Isometry3d& pose);
  /// Hand frame = gripper frame at the palm face centre (x approach, y closing).
  Eigen::Isometry3d hand_pose() const;

  int num_items() const { return static_cast<int>(items_.size()); }
  const Item& item(int i) const { return *items_[i]; }
  int catalogue_index(int i) const { return item_ids_[i]; }
  Eigen::Isometry3d item_pose(int i) const;
  Eigen::Vector3d item_velocity(int i) const;
  void set_item_pose(int i, const Eigen::Isometry3d& pose);
  /// Takes an item out of the world (bagged): parked far away, frozen, not rendered.
  void park_item(int i);
  bool parked(int i) const { return parked_[i]; }

  /// What a geom belongs to, and for items which one.
  Part part_of_geom(int geom, int* item = nullptr) const;
  /// Items touching the inner face of each pad with at least `min_force` N (bit i = item i).
  void pad_contacts(double min_force, unsigned* left, unsigned* right) const;
  /// Total contact normal force on palm and pads from items or table (N); `what`
  /// (optional) names the strongest contact, e.g. "palm on cotton_rounds, 31 N".
  double hand_contact_force(bool* palm_hit, std::string* what = nullptr) const;
  /// True once MuJoCo flagged the simulation unstable (it then resets the state).
  bool unstable() const { return d_->warning[mjWARN_BADQACC].number > 0; }
  /// Largest linear speed of an unparked item.
  double max_item_speed() const;

  const mjModel* model() const { return m_; }
  mjData* data() { return d_; }
  const mjData* data() const { return d_; }
  /// Which part of its item a geom is (index into Item::parts), -1 for non-items.
  int part_index(int geom) const { return geom_part_[geom]; }
  int palm_geom() const { return palm_geom_; }
  int pad_geom(int side) const { return pad_geom_[side]; }
  int table_geom() const { return table_geom_; }

 private:
  void apply_controls();

  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::vector<const Item*> items_;
  std::vector<int> item_ids_, item_body_, item_qpos_, item_dof_;
  std::vector<int> geom_item_, geom_part_;  ///< per geom: item index and part index, or -1
  std::vector<bool> parked_;
  std::vector<Eigen::Isometry3d> park_pose_;
  int hand_body_ = -1, hand_qpos_ = -1, hand_dof_ = -1, finger_body_[2]{}, finger_qpos_[2]{},
      finger_dof_[2]{}, palm_geom_ = -1, pad_geom_[2]{}, table_geom_ = -1, table_view_geom_ = -1, mocap_ = -1;
  int geom_bag_lo_ = -1, geom_bag_hi_ = -1;
  double gap_target_ = layout::kMaxOpening, max_force_ = 40.0, ramp_q_[2]{};
};

/// Pose from a position and (w, x, y, z) quaternion.
Eigen::Isometry3d make_pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_WORLD_H_
