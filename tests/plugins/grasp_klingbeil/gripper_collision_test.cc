// The gripper's boxes and the unseen-space rule of moved grasps, on hand-made grasps.
#include "gripper_collision.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace checkout::grasp_klingbeil {
namespace {

// A top-down grasp 1 m in front of the camera, closing along +x, `spread` wide.
RobustGrasp grasp_of_spread(double spread) {
  RobustGrasp g;
  g.contact[0] = {-0.5 * spread, 0, 1.0};
  g.contact[1] = {0.5 * spread, 0, 1.0};
  g.position = {0, 0, 1.0};
  g.spread = spread;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = Eigen::Vector3d::UnitX();
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitX());
  return g;
}

// Distance from the grasp's centre to the inner face of each finger box.
std::array<double, 2> inner_faces(const RobustGrasp& g, const PlannerConfig& c) {
  const std::array<Box, 3> boxes = gripper_boxes(g, c);
  std::array<double, 2> out{};
  for (int side = 0; side < 2; ++side) {
    const double centre = std::abs((boxes[side].centre - g.position).dot(g.rotation.col(1)));
    out[side] = centre - boxes[side].half_extent.y();
  }
  return out;
}

TEST(GraspKlingbeilGripperCollision, FingersStandFingerClearanceOutsideTheContacts) {
  const PlannerConfig c;
  for (double face : inner_faces(grasp_of_spread(0.050), c))
    EXPECT_NEAR(face, 0.025 + c.finger_clearance, 1e-9);
}

// robot_sim opens to spread + 20 mm but at most 90 mm: at s_max its pads stand
// 3.5 mm outside the contacts, where boxes at spread / 2 + clearance miss what
// they touch (work seeds: 5 of 24 single-item collisions at spreads 76-83 mm).
TEST(GraspKlingbeilGripperCollision, AtTheLargestOpeningTheFingersStandWhereThePadsAre) {
  PlannerConfig c;
  c.finger_clearance = 0.010;
  c.max_opening = 0.090;
  for (double face : inner_faces(grasp_of_spread(0.083), c)) EXPECT_NEAR(face, 0.045, 1e-9);
  for (double face : inner_faces(grasp_of_spread(0.060), c)) EXPECT_NEAR(face, 0.040, 1e-9);
  // A point 3.8 mm outside a contact is on the pad: counted.
  const int w = 200, h = 200;
  const Intrinsics k{500, 500, 99.5, 99.5};
  std::vector<float> xyz(3 * w * h, std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d p(0.0453, 0, 1.0);
  const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx)), v = 100;
  for (int a = 0; a < 3; ++a) xyz[3 * (v * w + u) + a] = static_cast<float>(p[a]);
  const SceneCloud scene{xyz.data(), w, h, k};
  c.collision_min_points = 1;
  EXPECT_EQ(count_points_in_boxes(gripper_boxes(grasp_of_spread(0.083), c), scene)[1], 1);
  EXPECT_THROW(config_from_json(R"({"max_opening": 0.08})"), std::invalid_argument)
      << "narrower than max_spread";
}

TEST(GraspKlingbeilGripperCollision, AMoveMayNotReachFurtherIntoTheUnseenSpace) {
  PlannerConfig c;  // collision_min_points 3
  c.unseen_move_tolerance = 0.0;
  EXPECT_FALSE(reaches_further_into_unseen({0, 24, 0}, {0, 24, 0}, c));
  EXPECT_TRUE(reaches_further_into_unseen({0, 24, 0}, {0, 27, 0}, c));
  EXPECT_FALSE(reaches_further_into_unseen({0, 2, 0}, {2, 1, 0}, c)) << "clear before and after";
  EXPECT_TRUE(reaches_further_into_unseen({0, 2, 0}, {0, 3, 0}, c)) << "clear before, not after";
  // A lying cylinder's far finger in the cylinder's own shadow: a few points
  // more after squaring are the same shadow.
  c.unseen_move_tolerance = 0.25;
  EXPECT_FALSE(reaches_further_into_unseen({0, 24, 0}, {0, 27, 0}, c));
  EXPECT_FALSE(reaches_further_into_unseen({0, 24, 0}, {0, 30, 0}, c));
  EXPECT_TRUE(reaches_further_into_unseen({0, 24, 0}, {0, 31, 0}, c));
  EXPECT_TRUE(reaches_further_into_unseen({0, 0, 0}, {0, 3, 0}, c)) << "a clear box stays clear";
  EXPECT_TRUE(reaches_further_into_unseen({0, 24, 0}, {3, 24, 0}, c)) << "per box";
  EXPECT_THROW(config_from_json(R"({"unseen_move_tolerance": -0.1})"), std::invalid_argument);
}

// The unseen space is counted against fingers shortened at their tips: a
// point unseen_tip_allowance or less above a fingertip, beside the contact, is
// the item's own shadow; one higher up the finger still counts, and the palm
// is unchanged.
TEST(GraspKlingbeilGripperCollision, UnseenBoxesLeaveTheFingertipsOut) {
  PlannerConfig c;
  c.collision_min_points = 1;
  const RobustGrasp g = grasp_of_spread(0.050);
  const int w = 200, h = 200;
  const Intrinsics k{500, 500, 99.5, 99.5};
  // Beside contact[0], inside its finger box: `above` over the fingertip (the
  // approach is +z, so up the finger is toward the camera).
  auto counts = [&](double above, bool unseen) {
    std::vector<float> xyz(3 * w * h, std::numeric_limits<float>::quiet_NaN());
    const Eigen::Vector3d p(-0.025 - c.finger_clearance - 0.5 * c.finger_thickness, 0,
                            1.0 + c.tip_overshoot - above);
    const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
    const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
    for (int a = 0; a < 3; ++a) xyz[3 * (v * w + u) + a] = static_cast<float>(p[a]);
    const SceneCloud scene{xyz.data(), w, h, k};
    return count_points_in_boxes(unseen ? unseen_boxes(g, c) : gripper_boxes(g, c), scene);
  };
  const double allow = c.unseen_tip_allowance;
  EXPECT_EQ(counts(0.5 * allow, false)[0], 1);
  EXPECT_EQ(counts(0.5 * allow, true)[0], 0);
  EXPECT_EQ(counts(allow + 0.004, true)[0], 1);
  c.unseen_tip_allowance = 0;
  EXPECT_EQ(counts(0.002, true)[0], 1);
  const std::array<Box, 3> a = gripper_boxes(g, c), b = unseen_boxes(g, c);
  EXPECT_TRUE(a[2].centre.isApprox(b[2].centre) && a[2].half_extent.isApprox(b[2].half_extent));
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
