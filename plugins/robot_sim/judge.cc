#include "judge.h"

#include <cmath>

namespace checkout::robot_sim {

LiftSnapshot snapshot_for_judge(const World& w) {
  LiftSnapshot s;
  const Eigen::Isometry3d hand = w.hand_pose();
  s.hand_z = hand.translation().z();
  for (int i = 0; i < w.num_items(); ++i) {
    s.in_hand.push_back(hand.inverse() * w.item_pose(i));
    s.z.push_back(w.item_pose(i).translation().z());
    s.parked.push_back(w.parked(i));
  }
  return s;
}

nlohmann::json LiftVerdict::to_json() const {
  return {{"outcome", outcome},
          {"item", item},
          {"rise_m", rise_m},
          {"hand_rise_m", hand_rise_m},
          {"rotation_deg", rotation_deg},
          {"slip_m", slip_m}};
}

LiftVerdict judge_lift(const World& w, const LiftSnapshot& before) {
  LiftVerdict v;
  const Eigen::Isometry3d hand = w.hand_pose();
  v.hand_rise_m = hand.translation().z() - before.hand_z;
  int best = -1, lifted = 0;
  double best_rise = -1e9;
  for (int i = 0; i < w.num_items() && i < static_cast<int>(before.z.size()); ++i) {
    if (w.parked(i) || before.parked[i]) continue;
    const double rise = w.item_pose(i).translation().z() - before.z[i];
    lifted += rise > kLiftedRise;
    if (rise > best_rise) {
      best_rise = rise;
      best = i;
    }
  }
  if (best < 0) {
    v.outcome = "SLIPPED";
    return v;
  }
  v.item = w.item(best).name;
  v.rise_m = best_rise;
  const Eigen::Isometry3d now = hand.inverse() * w.item_pose(best);
  const Eigen::Isometry3d& then = before.in_hand[best];
  v.rotation_deg = Eigen::AngleAxisd(then.linear().transpose() * now.linear()).angle() * 180.0 /
                   3.14159265358979;
  v.slip_m = (now.translation() - then.translation()).norm();
  if (lifted >= 2)
    v.outcome = "TWO_ITEMS";
  else if (v.hand_rise_m <= 0 || best_rise < kMinRiseFraction * v.hand_rise_m)
    v.outcome = "SLIPPED";
  else if (v.rotation_deg > kMaxHeldRotationDeg)
    v.outcome = "ROTATED";
  else
    v.outcome = "HELD";
  return v;
}

}  // namespace checkout::robot_sim
