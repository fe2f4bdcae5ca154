// SimRobot's grasp: the approach, the close and the judged outcome
// (execute_grasp), and the lift that tells what the hand holds (lift).
#include <bit>
#include <cmath>
#include <sstream>

#include "checkout/plugin_guard.h"
#include "hand_geometry.h"
#include "sim_robot.h"

namespace checkout::robot_sim {

Outcome SimRobot::execute_grasp(const GraspCommand& g) {
  using namespace layout;
  begin_signals(false);
  // A grasp starts with an open hand: closed on something (two items judged at the
  // last close, say), the fingers open where they are before the hand moves.
  if (std::max(signals_.pad[0], signals_.pad[1]) >= 0.3) {
    open_gripper(kMaxOpening);
    settle(*world_, 0.5);
  }
  const Eigen::Matrix3d R = g.pose.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0)
    throw sdk::InvalidInput("execute_grasp: grasp orientation is not a rotation");
  if (!g.pose.translation().allFinite() || !(g.spread >= 0) || !(g.grasp_depth >= 0))
    throw sdk::InvalidInput("execute_grasp: grasp position, spread or depth not finite and >= 0");
  const Eigen::Vector3d a = R.col(0);
  grasped_mask_ = 0;
  truth_ = LiftVerdict{};
  held_ = -1;
  auto fault = [&](const std::string& why) {
    signals_.motion_fault = true;
    signals_.motion_fault_message = why;
    sample_signals();
    return judged({GraspResult::kCollision, why});
  };
  if (a.z() > 0.2) return fault("approach from below the table surface is unreachable");
  // The planner's hand model (grasp_klingbeil's tip_overshoot, finger_clearance):
  // fingertips 5 mm past the contacts, fingers opened past the spread.
  const double gap_open = std::clamp(g.spread + 0.02, 0.03, kMaxOpening);
  Eigen::Isometry3d hand =
      make_pose(g.pose.translation() - (kPadLength - 0.005) * a, Eigen::Quaterniond(R));
  // Keep the fingertips 3 mm above the table: back off along the approach.
  const double low = lowest_z(hand, gap_open);
  if (low < 0.003) {
    if (a.z() < -0.2)
      hand.translation() -= a * (0.003 - low) / (-a.z());
    else
      hand.translation().z() += 0.003 - low;
  }
  Eigen::Isometry3d pre = hand;
  pre.translation() -= 0.10 * a;
  world_->teleport_hand(pre);
  world_->set_grip(gap_open, config_.grip_force_n);
  world_->set_gap_now(gap_open);
  mj_forward(world_->model(), world_->data());
  for (int c = 0; c < world_->data()->ncon; ++c) {
    const mjContact& con = world_->data()->contact[c];
    const Part pa = world_->part_of_geom(con.geom1), pb = world_->part_of_geom(con.geom2);
    const bool ha = pa == Part::kPalm || pa == Part::kPadLeft || pa == Part::kPadRight;
    const bool hb = pb == Part::kPalm || pb == Part::kPadLeft || pb == Part::kPadRight;
    if (ha != hb && con.dist < -0.001) {
      go_home();
      return fault("pre-grasp pose is inside the scene");
    }
  }
  // The grasp's own estimate of where the item will sit in the hand: the planned
  // contact midpoint, in the hand frame as executed (after any back-off above).
  grip_in_hand_ = hand.inverse() * g.pose.translation();
  grip_spread_ = g.spread;
  grasp_xy_ = g.pose.translation();
  grasp_approach_ = a;
  grasp_closing_ = R.col(1);
  bool blocked = false;
  track_wrist_ = true;
  move_hand(hand, 0.15, 25.0, &blocked);
  track_wrist_ = false;
  if (blocked) {
    const GripperSignals approach = signals_;
    move_hand(pre, 0.2, 0, &blocked);
    go_home();
    settle(*world_, 1.0);
    sample_signals();
    signals_.motion_fault = true;
    signals_.motion_fault_message = approach.motion_fault_message;
    signals_.wrist_max = approach.wrist_max;
    return judged({GraspResult::kCollision, "blocked on approach: " + block_reason_});
  }
  world_->set_grip(0, config_.grip_force_n);
  double last = world_->gap();
  for (int k = 0, calm = 0; k < 750 && calm < 25; ++k) {
    world_->step();
    calm = std::abs(world_->gap() - last) < 2e-6 ? calm + 1 : 0;
    last = world_->gap();
  }
  restart_minima();
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  const double gap = world_->gap();
  check_stable("execute_grasp");
  std::ostringstream msg;
  msg.precision(3);
  if (gap < 0.003 || (left | right) == 0) {
    msg << "fingers closed on nothing (gap " << gap * 1000 << " mm)";
    return judged({GraspResult::kMissed, msg.str()});
  }
  grasped_mask_ = left | right;
  const unsigned both = left & right;
  if (std::popcount(grasped_mask_) >= 2 && left && right && std::popcount(both) != 1) {
    msg << "fingers closed on two items";
    for (int i = 0; i < world_->num_items(); ++i)
      if (grasped_mask_ & (1u << i)) msg << ' ' << world_->item(i).name;
    return judged({GraspResult::kTwoItems, msg.str()});
  }
  if (both == 0) {
    msg << "only one finger touches the item (gap " << gap * 1000 << " mm)";
    return judged({GraspResult::kMissed, msg.str()});
  }
  const int it = std::countr_zero(both);
  // How far the pads' centre line passes from the centre of mass: the lever of the
  // gravity torque the pads' friction must hold on the lift.
  Eigen::Vector3d com = world_->item_pose(it).translation() - g.pose.translation();
  com.z() = 0;
  Eigen::Vector3d closing = R.col(1);
  closing.z() = 0;
  if (closing.norm() > 1e-6) com -= com.dot(closing.normalized()) * closing.normalized();
  const double lever = com.norm();
  msg << "closed on " << world_->item(it).name << " at " << gap * 1000 << " mm, " << lever * 1000
      << " mm from its centre";
  return judged({GraspResult::kHeld, msg.str()});
}

int SimRobot::find_held(unsigned* in_hand) const {
  unsigned left = 0, right = 0;
  world_->pad_contacts(0.3, &left, &right);
  *in_hand = left | right;
  const unsigned both = left & right;
  return both ? std::countr_zero(both) : -1;
}

Outcome SimRobot::lift() {
  begin_signals(true);
  const int n = world_->num_items();
  std::vector<double> z0(n);
  for (int i = 0; i < n; ++i) z0[i] = world_->item_pose(i).translation().z();
  const int main_item = grasped_mask_ ? std::countr_zero(grasped_mask_) : -1;
  const Eigen::Isometry3d rel0 = main_item >= 0
                                     ? world_->hand_pose().inverse() * world_->item_pose(main_item)
                                     : Eigen::Isometry3d::Identity();
  const LiftSnapshot before = snapshot_for_judge(*world_);
  Eigen::Isometry3d up = world_->hand_target();
  up.translation().z() += 0.20;
  bool blocked = false;
  // 20 cm in 1.5 s (peak 0.53 m/s^2, a PR2-like pace), then hold 1 s. The driver
  // lifts whatever the runner judged held; only the truth below knows better.
  move_hand(up, 0.2 / 1.5, 0, &blocked);
  run(500);
  truth_ = judge_lift(*world_, before);
  if (main_item < 0) return judged({GraspResult::kMissed, "lift: the gripper closed on nothing"});
  // Up with the hand: pinched by both pads, or risen with it (a long item may pivot
  // between the pads and hang, so its centre rises less than the hand).
  unsigned pinched = 0;
  const int between = find_held(&pinched);
  check_stable("lift");
  std::vector<int> lifted;
  for (int i = 0; i < n; ++i)
    if (!world_->parked(i) &&
        (i == between || world_->item_pose(i).translation().z() - z0[i] > 0.05))
      lifted.push_back(i);
  std::ostringstream msg;
  msg.precision(3);
  if (lifted.empty()) {
    held_ = -1;
    settle(*world_, 1.5);
    msg << world_->item(main_item).name << " slipped out during the lift";
    return judged({GraspResult::kSlipped, msg.str()});
  }
  held_ = between >= 0 ? between : lifted.front();
  if (lifted.size() >= 2) {
    msg << "lifted " << lifted.size() << " items:";
    for (int i : lifted) msg << ' ' << world_->item(i).name;
    return judged({GraspResult::kTwoItems, msg.str()});
  }
  if (between < 0) {
    // Risen but no longer pinched: it rests on something the hand carries (a finger).
    held_ = -1;
    msg << world_->item(lifted.front()).name << " lost the grip during the lift";
    settle(*world_, 1.5);
    return judged({GraspResult::kSlipped, msg.str()});
  }
  const Eigen::Isometry3d rel1 = world_->hand_pose().inverse() * world_->item_pose(held_);
  msg << "holding " << world_->item(held_).name << ", slip "
      << (rel1.translation() - rel0.translation()).norm() * 1000 << " mm";
  return judged({GraspResult::kHeld, msg.str()});
}

}  // namespace checkout::robot_sim
