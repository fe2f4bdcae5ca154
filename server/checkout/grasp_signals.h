// What happened to a grasp, inferred from what a parallel-gripper driver can
// measure (checkout_gripper_signals): finger opening, actuator effort, pad
// pressure and wrist force. No item identities, no simulator truth.
#ifndef CHECKOUT_SERVER_CHECKOUT_GRASP_SIGNALS_H_
#define CHECKOUT_SERVER_CHECKOUT_GRASP_SIGNALS_H_

#include <nlohmann/json.hpp>
#include <string>

#include "checkout/plugin.h"

namespace checkout::runner {

/// Thresholds of the inference; RunnerConfig carries one (config keys under
/// runner.signals). Defaults were set on robot_sim signal traces (work seed 7).
struct GraspSignalConfig {
  /// Missed: the opening is at or below this, i.e. the fingers reached the closed
  /// stop (robot_sim's stops 1 mm short of each other; a PR2 reads about 0-2 mm).
  double closed_opening_m = 0.004;
  /// A pad is pressed when its normal force is at least this.
  double min_pad_force_n = 0.3;
  /// Two items: the fingers stopped wider than the planned spread by more than this.
  /// It must stay below how far past the spread the driver opens (robot_sim: 20 mm)
  /// and above the planner's spread error on one item: on the work seeds 2-5 (184
  /// true single-item holds, checkout-sim grasp --trials 5) the fingers stopped
  /// opening - spread = -19 to +17.5 mm wider, p95 10.7, p99 13.5 mm (the depth
  /// frame places a curved item's contacts inside its silhouette). 6 mm, set from
  /// one hand-placed box, called 37 of those 184 two items; 14 mm calls 1.
  double two_items_extra_m = 0.014;
  /// Slipped: during lift or present the opening fell by more than this below the
  /// opening the grasp closed at (the item slid or turned toward a thinner part).
  double slip_opening_drop_m = 0.010;
  /// Slipped: during lift or present the effort fell below this fraction of the
  /// effort the grasp closed with (the fingers met no more resistance).
  double slip_effort_fraction = 0.5;
  /// Collision: the sustained wrist force during the approach exceeded this.
  double collision_wrist_force_n = 40.0;
  /// Once lifted, an item is held with hold_safety x its weight / (2
  /// hold_friction) per finger, at least hold_min_n (drivers with set_grip_force,
  /// ABI 1.4; 0 = hold with the grasp's force, the default). The weight is what
  /// the wrist feels. 0.3 is below the friction of a rubber pad on card and
  /// plastic (the catalogue's 0.45-0.65); the safety covers the wrist's turns and
  /// an item held off its centre. For a real gripper, whose full force crushes a
  /// blister pack: hold_safety 2. Off by default because on robot_sim it costs
  /// reads: at 40 N the antiseptic tube creeps 12.6 mm out of the pads over 24
  /// views (at 20 N 0.3 mm; the 620 g soda bottle holds at 20 N, slips out at
  /// 10 N), and the creep shows labels the pads covered. Work seeds (single 1-2 x
  /// 50, cluttered 1-4 x 6 and very-cluttered 1-3 x 6), hold off -> hold_safety 2,
  /// hold_min_n 20: single checkouts right 95 -> 94/100, slips 17 -> 13; clutter
  /// items bagged and read 190 -> 178/202, barcode_not_found 111 -> 134.
  double hold_safety = 0.0;
  double hold_friction = 0.3;
  double hold_min_n = 20.0;
  /// Squeezed out: after the lift or a view, the two pads press on average less
  /// than this fraction of the fingers' effort. The rest of the effort is borne
  /// along the fingers: the item sits on a slope between the pads (a roll held
  /// off its diameter, a tube on its shoulder), and the squeeze itself pushes it
  /// toward the fingertips. The runner then sets it down and grasps again, and
  /// holds that item from then on with its weight's force (squeezed_hold_force_n):
  /// in robot_sim the squeeze's creep grows with the force (the antiseptic tube:
  /// 12.6 mm over a scan at 40 N, 0.3 mm at 20 N).
  /// 0 = never. robot_sim traces (work seeds 1 and 4, cluttered and
  /// very-cluttered, 63 scans): 11 went below 0.95 and 8 of those lost the item
  /// (in a view or on the way to the bag); 3 of the 52 above it did. Easing the
  /// grip to twice the weight's need instead was tried: 7 of 9 eased items still
  /// slipped out.
  double squeeze_pad_fraction = 0.95;
};

/// Sets the fields named in `j` (keys = the field names above, numbers).
/// @throws std::invalid_argument naming an unknown key, a non-number or a value
///   out of range (every threshold must be >= 0, slip_effort_fraction and
///   squeeze_pad_fraction <= 1,
///   hold_friction in (0, 2]).
void apply_json(const nlohmann::json& j, GraspSignalConfig& c);
nlohmann::json to_json(const GraspSignalConfig& c);

/// The force per finger to hold a lifted item with (see hold_safety), from the
/// weight the wrist feels after the lift (-wrist_force_n z); 0 when the wrist is
/// not measured or hold_safety is 0.
double hold_force_n(const checkout_gripper_signals& lifted, const GraspSignalConfig& c);

/// Whether the pads press less than squeeze_pad_fraction of the effort (see
/// there); false when the pads or the effort are not measured.
bool squeezed_out(const checkout_gripper_signals& s, const GraspSignalConfig& c);

/// The force per finger to hold an item with once it was squeezed out of a
/// grasp at full force (see squeeze_pad_fraction): as hold_force_n, with
/// hold_safety 2 when the hold is off; 0 when the wrist is not measured.
double squeezed_hold_force_n(const checkout_gripper_signals& lifted, const GraspSignalConfig& c);

/// The inferred outcome, with the rule that decided it in words.
struct GraspVerdict {
  int32_t result = CHECKOUT_GRASP_HELD;  ///< checkout_grasp_result (never UNJUDGED)
  std::string reason;
};

/// Judges a grasp just closed (after execute_grasp): collision, missed, two items
/// or held. `planned_spread_m` is the executed grasp's spread.
/// @pre the signals measure the opening or the pads (see can_judge).
GraspVerdict judge_closed(const checkout_gripper_signals& s, double planned_spread_m,
                          const GraspSignalConfig& c);

/// Judges whether the hand still holds what it closed on, after a lift or a
/// present: slipped or held. `closed` are the signals right after the grasp closed.
/// @pre can_judge(s) and can_judge(closed).
GraspVerdict judge_holding(const checkout_gripper_signals& s,
                           const checkout_gripper_signals& closed, const GraspSignalConfig& c);

/// True when the signals measure the opening or the pads, the least the
/// inference needs; otherwise the runner falls back to the driver's own verdict.
bool can_judge(const checkout_gripper_signals& s);

/// True when a pad is still pressed: something may be in the hand.
bool something_in_hand(const checkout_gripper_signals& s, const GraspSignalConfig& c);

/// The measured fields as JSON (for ledger events and recorded fixtures).
nlohmann::json signals_json(const checkout_gripper_signals& s);

/// Inverse of signals_json (fixtures recorded from a driver).
/// @throws std::invalid_argument naming the missing or malformed field.
checkout_gripper_signals signals_from_json(const nlohmann::json& j);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_GRASP_SIGNALS_H_
