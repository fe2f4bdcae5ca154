// SimRobot::push (ABI 1.2): the empty hand nudges items apart, through the physics.
#include <cmath>
#include <sstream>

#include "checkout/plugin_guard.h"
#include "sim_robot.h"

namespace checkout::robot_sim {

Outcome SimRobot::push(const PushCommand& p) {
  using namespace layout;
  if (held_ >= 0) throw sdk::InvalidInput("push: the hand holds an item");
  if (!p.start.allFinite() || !p.direction.allFinite() || !std::isfinite(p.distance))
    throw sdk::InvalidInput("push: start, direction and distance must be finite");
  if (std::abs(p.direction.z()) > 1e-6 || std::abs(p.direction.norm() - 1) > 1e-6)
    throw sdk::InvalidInput("push: direction must be a horizontal unit vector");
  if (!(p.distance > 0 && p.distance <= 0.40))
    throw sdk::InvalidInput("push: distance must be in (0, 0.4] m");
  if (!(p.start.z() >= 0.003 && p.start.z() <= 0.15))
    throw sdk::InvalidInput("push: the start must be 3-150 mm above the table");
  begin_signals(false);
  std::vector<bool> parked_before(world_->num_items());
  for (int i = 0; i < world_->num_items(); ++i) parked_before[i] = world_->parked(i);
  // Fingers closed, pointing down; the closing axis along the push, so that a
  // pad's outer face (23 mm wide, 42 mm tall) meets the items.
  go_home();
  world_->set_grip(0, config_.grip_force_n);
  world_->set_gap_now(0);
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitZ();
  R.col(1) = p.direction;
  R.col(2) = R.col(0).cross(R.col(1));
  auto hand_at = [&](const Eigen::Vector3d& tip) {
    return make_pose(tip + Eigen::Vector3d(0, 0, kPadLength), Eigen::Quaterniond(R));
  };
  const Eigen::Vector3d end = p.start + p.distance * p.direction;
  Eigen::Isometry3d above = hand_at(p.start);
  above.translation().z() = std::max(above.translation().z() + 0.15, 0.30);
  bool blocked = false;
  move_hand(above, 0.3, 0, &blocked);
  std::string stopped;
  track_wrist_ = true;
  // Down beside the items (stopped on contact: it came down on one), then along.
  move_hand(hand_at(p.start), 0.10, 15.0, &blocked);
  if (blocked) {
    stopped = "stopped on the way down";
  } else {
    move_hand(hand_at(end), 0.05, 30.0, &blocked);
    if (blocked) stopped = "stopped while pushing";
  }
  track_wrist_ = false;
  const GripperSignals during = signals_;
  Eigen::Isometry3d up = world_->hand_target();
  up.translation().z() += 0.15;
  move_hand(up, 0.2, 0, &blocked);
  go_home();
  settle(*world_, 1.5);
  check_stable("push");
  sample_signals();
  signals_.wrist_max = during.wrist_max;
  signals_.motion_fault = during.motion_fault;
  signals_.motion_fault_message = during.motion_fault_message;
  std::ostringstream msg;
  msg << (stopped.empty() ? "pushed" : stopped + " (" + block_reason_ + ")");
  for (int i = 0; i < world_->num_items(); ++i)
    if (world_->parked(i) && !parked_before[i]) {
      ++lost_;
      lost_names_.push_back(world_->item(i).name);
      msg << "; " << world_->item(i).name << " fell off the table";
    }
  return judged({GraspResult::kHeld, msg.str()});
}

}  // namespace checkout::robot_sim
