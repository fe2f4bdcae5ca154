// The simulator's verdict on a lift, from its true state: what really happened,
// kept apart from what the driver reports (the experiment report shows both).
#ifndef CHECKOUT_ROBOT_SIM_JUDGE_H_
#define CHECKOUT_ROBOT_SIM_JUDGE_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "world.h"

namespace checkout::robot_sim {

/// Largest rotation of the item relative to the hand over the lift and hold for
/// HELD: 5 deg. Why: the grasp's estimate of where the item sits in the hand places
/// it before the camera, back on the table and in the bag; 5 deg turns the far end
/// of a 100 mm lever by 9 mm, about the clearance those motions leave; and a grip
/// that has started to pivot is sliding, which gravity does not stop (the lying
/// bottle held 100 mm off centre pivoted 70 deg). A firm grip turns < 1 deg
/// (contact compliance; README has the measured distribution).
inline constexpr double kMaxHeldRotationDeg = 5.0;
/// "Rose with the hand": its centre rose at least this fraction of the hand's rise.
inline constexpr double kMinRiseFraction = 0.8;
/// Another item whose centre rose more than this came up too (TWO_ITEMS).
inline constexpr double kLiftedRise = 0.05;

/// Item poses in the hand frame and heights before a lift.
struct LiftSnapshot {
  double hand_z = 0;
  std::vector<Eigen::Isometry3d> in_hand;
  std::vector<double> z;
  std::vector<bool> parked;
};
LiftSnapshot snapshot_for_judge(const World& world);

/// What really came of a lift: "HELD", "ROTATED" (rose with the hand but turned
/// more than kMaxHeldRotationDeg in it), "SLIPPED" (nothing rose with the hand) or
/// "TWO_ITEMS".
struct LiftVerdict {
  std::string outcome = "NOT_LIFTED";
  std::string item;  ///< the item that rose most, empty when none
  double rise_m = 0, hand_rise_m = 0, rotation_deg = 0, slip_m = 0;
  nlohmann::json to_json() const;
};
LiftVerdict judge_lift(const World& world, const LiftSnapshot& before);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_JUDGE_H_
