// SimRobot's two ways of letting go: the item put back on the table in another
// orientation (place_back), and the carry to the bag and the release into it
// (drop_in_bag).
#include <cmath>

#include "checkout/plugin_guard.h"
#include "hand_geometry.h"
#include "sim_robot.h"

namespace checkout::robot_sim {
namespace {

// A pad pressing less than this holds nothing (drop_in_bag's grip test).
constexpr double kPadHoldN = 0.3;
// The place-back's roll about the pads' width axis (see place_back).
constexpr double kPlaceBackRollDeg = 45;
// At most this between the pads, held higher than 0.6 x that above the table: a
// flat pack standing on an edge, the pads on its two largest faces (see place_back).
constexpr double kFlatPackGapM = 0.025;

// Raises the hand until palm and pads are `clearance` above the table.
void keep_above_table(Eigen::Isometry3d* hand, double gap, double clearance) {
  const double low = lowest_z(*hand, gap);
  if (low < clearance) hand->translation().z() += clearance - low;
}

}  // namespace

Outcome SimRobot::place_back() {
  begin_signals(false);
  // Where the item is and how big it is are unknown to a robot: carry the grasp
  // point back over the spot it was picked from and lower it until the wrist feels
  // the table take the load. Turned so that other faces meet the pads next time:
  // (a) a quarter turn about the closing axis (a box stands on an end: a new face
  // pair on top), or (b) rolled kPlaceBackRollDeg about the pads' width axis and
  // let go, so that it rolls or tips onto the faces the pads held. (b) is for an
  // item held about as high as it is wide, the contacts 0.3-0.6 x the opening
  // above the table: a cylinder lying across the pads, whose label facing a pad
  // a turn about the closing axis keeps facing the next top-down grasp's pads.
  // A flat box (contacts lower) would land back flat, a standing bottle (higher)
  // falls over and rolls away (work seed 1, single #6: tums off the table).
  // (b) is also for a flat pack standing on an edge, held across at most
  // kFlatPackGapM higher than 0.6 x the opening: its largest faces, one of them
  // often the label's, are at the pads, and a quarter turn about the closing axis
  // only stands it on another edge with the same faces at the next grasp's pads
  // (at the honest grip from the weight, 20 N, no creep in the pads shows the
  // label: work seeds, paracetamol and plasters). Rolled, it tips over onto one of
  // the faces the pads held (physics_test). Never (b) twice in a row. A full
  // quarter turn about the width axis is out of reach: the lower finger would be
  // under the item, the 124 mm palm's edge on the table.
  const double gap = world_->gap();
  const double held_at = grasp_xy_.z() / std::max(gap, 1e-3);
  const bool lying_cylinder = held_at >= 0.3 && held_at <= 0.6;
  const bool flat_pack_on_edge = gap <= kFlatPackGapM && held_at > 0.6;
  const bool roll = !rolled_last_ && (lying_cylinder || flat_pack_on_edge);
  rolled_last_ = roll;
  const Eigen::Isometry3d hand_now = world_->hand_pose();
  Eigen::Vector3d y0 = hand_now.linear().col(1);
  y0.z() = 0;
  if (y0.norm() < 0.2) y0 = Eigen::Vector3d::UnitY();
  y0.normalize();
  Eigen::Matrix3d rot;
  const bool top_down = std::abs(grasp_approach_.z()) > 0.7;
  if (top_down && roll) {
    rot = frame(-Eigen::Vector3d::UnitZ(), y0) *
          Eigen::AngleAxisd(kPlaceBackRollDeg * M_PI / 180, Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
  } else if (top_down) {
    rot = frame(Eigen::Vector3d::UnitZ().cross(y0), y0);
  } else {
    rot = frame(-Eigen::Vector3d::UnitZ(), y0);
  }
  Eigen::Isometry3d low = Eigen::Isometry3d::Identity();
  low.linear() = rot;
  low.translation() = Eigen::Vector3d(grasp_xy_.x(), grasp_xy_.y(), 0) - rot * grip_in_hand_;
  keep_above_table(&low, world_->gap(), 0.004);
  Eigen::Isometry3d above = low;
  above.translation().z() = std::max(above.translation().z(), 0.0) + 0.25;
  bool blocked = false;
  move_hand(above, 0.3, 0, &blocked);
  // Rolled, down until the wrist feels the table (through the item or a
  // fingertip): an item let go above the table falls onto the lower finger's
  // slope and rolls back down it.
  if (top_down && roll) low.translation().z() -= 0.02;
  descend_until_contact(low, 0.10, 2.0);
  // Rolled, the item rests on an edge (or its mantle) and leans on the lower
  // finger. Drawn out along their length or lifted, the fingers' friction turns
  // it back onto its old face (physics_test); they slide out sideways instead,
  // along the pads' width axis, past the end of anything the hand can hold, and
  // the item tips or stays rolled as it lies.
  open_gripper(top_down && roll ? std::min(world_->gap() + 0.03, layout::kMaxOpening)
                                : layout::kMaxOpening);
  world_->step(100);
  Eigen::Isometry3d back = world_->hand_target();
  if (top_down && roll) {
    // Toward the middle of the table: the pads' friction drags the item a few cm
    // along; away from the middle, a few place-backs carried a tube 18 cm toward
    // the edge (work seed 1, single #21).
    const Eigen::Vector3d middle(0.5 * (layout::kTableX[0] + layout::kTableX[1]), 0, 0);
    Eigen::Vector3d side = rot.col(2);
    if (side.dot(middle - grasp_xy_) < 0) side = -side;
    back.translation() += 0.13 * side + Eigen::Vector3d(0, 0, 0.005);
    move_hand(back, 0.1, 0, &blocked);
    back.translation().z() += 0.08;
  } else {
    back.translation() -= 0.08 * rot.col(0);
    back.translation().z() += 0.05;
  }
  const int it = held_;
  held_ = -1;
  move_hand(back, 0.2, 0, &blocked);
  go_home();
  settle(*world_, 2.0);
  check_stable("place_back");
  sample_signals();
  if (it < 0) return judged({GraspResult::kSlipped, "place_back: nothing in the hand"});
  if (world_->parked(it)) {
    ++lost_;
    lost_names_.push_back(world_->item(it).name);
    return judged(
        {GraspResult::kSlipped, world_->item(it).name + " fell off the table while placed back"});
  }
  return judged({GraspResult::kHeld,
                 "placed " + world_->item(it).name + " back " +
                     (top_down && roll ? "rolled about the pads' width axis" : "turned 90 deg")});
}

void SimRobot::drop_in_bag() {
  begin_signals(true);
  if (signals_.opening <= 0.004 || std::min(signals_.pad[0], signals_.pad[1]) < kPadHoldN)
    throw sdk::Fault("drop_in_bag: the gripper holds nothing (pads not pressed)");
  const int it = held_;
  Eigen::Isometry3d t = world_->hand_target();
  t.translation().z() = std::max(t.translation().z(), 0.30);
  bool blocked = false;
  move_hand(t, 0.3, 0, &blocked);
  // The grasp point over the bag, 40 cm up, then down until the wrist feels the
  // bag's floor (or what lies in it) or the hand is 3 cm above the floor: dropped
  // from above the rim, a bouncy item can land beside the bag. The fingers point
  // down and the closing axis is level, whatever the last view did to the wrist:
  // released with the closing axis vertical, the item lies on the lower finger
  // and rides away with it (physics_test: blister plasters held across their
  // 85 mm, last seen flipped at 90 deg, were carried off and lost, yet charged).
  Eigen::Vector3d level = grasp_closing_;
  level.z() = 0;
  if (level.norm() < 0.2) level = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d rot = frame(-Eigen::Vector3d::UnitZ(), level);
  t.linear() = rot;
  t.translation() = layout::kBagCentre + Eigen::Vector3d(0, 0, 0.40) - rot * grip_in_hand_;
  move_hand(t, 0.3, 0, &blocked);
  // The pads tell whether anything is still in the hand: a pad without force for
  // 10 ms (5 steps, as the wrist's collision test). A single step is MuJoCo
  // dropping a contact: a duct tape roll held by its flat faces read 0 N on both
  // pads for one step of 2780 at the bag floor and was still pinched (work seed 2,
  // single #6), yet was reported lost and carried home.
  if (signals_.opening_min <= 0.004 || grip_low_ < kPadHoldN) {
    held_ = -1;
    go_home();
    settle(*world_, 2.0);
    if (it >= 0 && world_->parked(it)) {
      ++lost_;
      lost_names_.push_back(world_->item(it).name);
    }
    throw sdk::Fault("drop_in_bag: the hand lost its grip on the way to the bag (pads released)");
  }
  // From here the grasp point is over the bag's opening: an item that slips out on
  // the way down falls into the bag, as the release would have dropped it. An
  // antiseptic tube turned toward its fingertips by the scan slid out of them on
  // the way down and lay in the bag, yet was counted lost (work seed 1, cluttered
  // #1). Whether it stayed in is judged below, as after any release.
  Eigen::Isometry3d inside = t;
  inside.translation().z() -= 0.40;
  keep_above_table(&inside, world_->gap(), layout::kBagCentre.z() + 0.03);
  descend_until_contact(inside, 0.2, 2.0);
  track_hold_ = false;
  open_gripper(layout::kMaxOpening);
  world_->step(400);
  rolled_last_ = false;
  check_stable("drop_in_bag");
  held_ = -1;
  const Eigen::Vector3d& b = layout::kBagCentre;
  for (int i = 0; i < world_->num_items(); ++i) {
    if (world_->parked(i)) continue;
    const Eigen::Vector3d p = world_->item_pose(i).translation();
    if (std::abs(p.x() - b.x()) < 0.17 && std::abs(p.y() - b.y()) < 0.14 && p.z() < b.z() + 0.28) {
      world_->park_item(i);
      gone_[static_cast<size_t>(i)] = 1;
      ++bagged_;
      bagged_names_.push_back(world_->item(i).name);
    }
  }
  move_hand(t, 0.3, 0, &blocked);
  go_home();
  // An item that missed the bag is the simulator's knowledge, not the robot's: the
  // experiment judges it from truth(); the runner learns of it from the next frame.
  if (it >= 0 && !world_->parked(it)) {
    settle(*world_, 1.0);
    if (world_->parked(it)) {
      ++lost_;
      lost_names_.push_back(world_->item(it).name);
    }
  }
  sample_signals();
}
}  // namespace checkout::robot_sim
