// The items of a top-down view as blobs, and which stand clear of the others.
#include "item_blobs.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

// A table 1 m below a downward camera, 1 cm per pixel, 60 x 60 px; height above
// it = 1 - z.
PlanningImage table_image() {
  PlanningImage img = testing::flat_planning_image();
  img.plane_n = {0, 0, -1};
  img.plane_d = 1;
  return img;
}

// Raises columns [u0, u1] of rows [v0, v1] by `h` metres.
void raise(PlanningImage* img, int u0, int u1, int v0, int v1, float h) {
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) img->xyz[3 * (static_cast<size_t>(v) * 60 + u) + 2] = 1.f - h;
}

// A top-down grasp across columns u0..u1 of row 30.
RobustGrasp grasp_across(int u0, int u1) {
  RobustGrasp g;
  g.contact[0] = {(u0 - 29.5) / 100.0, 0.005, 1.0};
  g.contact[1] = {(u1 - 29.5) / 100.0, 0.005, 1.0};
  g.position = 0.5 * (g.contact[0] + g.contact[1]);
  g.spread = (u1 - u0) / 100.0;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = Eigen::Vector3d::UnitX();
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitX());
  return g;
}

TEST(GraspKlingbeilItemBlobs, ALoneItemIsOneIsolatedBlob) {
  PlanningImage img = table_image();
  raise(&img, 10, 19, 25, 35, 0.05f);
  const PlannerConfig c;
  const ItemBlobs b = find_item_blobs(img, c);
  ASSERT_TRUE(b.known);
  EXPECT_EQ(b.count, 1);
  EXPECT_TRUE(b.lone());
  const RobustGrasp g = grasp_across(9, 20);
  EXPECT_EQ(blob_under(b, img, g), 1);
  EXPECT_TRUE(on_isolated_item(b, img, g, c));
  // Beside the item, on the table: no blob under it.
  EXPECT_EQ(blob_under(b, img, grasp_across(30, 40)), 0);
  EXPECT_FALSE(on_isolated_item(b, img, grasp_across(30, 40), c));
}

TEST(GraspKlingbeilItemBlobs, ANeighbourWithinTheClearanceIsNear) {
  const PlannerConfig c;  // move_clearance 3 cm = 3 px here
  PlanningImage far = table_image();
  raise(&far, 10, 19, 25, 35, 0.05f);
  raise(&far, 24, 30, 25, 35, 0.03f);  // 4 cm away
  const ItemBlobs bf = find_item_blobs(far, c);
  EXPECT_EQ(bf.count, 2);
  EXPECT_FALSE(bf.lone());
  EXPECT_TRUE(on_isolated_item(bf, far, grasp_across(9, 20), c));
  PlanningImage near = table_image();
  raise(&near, 10, 19, 25, 35, 0.05f);
  raise(&near, 22, 30, 25, 35, 0.03f);  // 2 cm away
  const ItemBlobs bn = find_item_blobs(near, c);
  EXPECT_EQ(bn.count, 2);
  EXPECT_FALSE(on_isolated_item(bn, near, grasp_across(9, 20), c));
  EXPECT_FALSE(on_isolated_item(bn, near, grasp_across(21, 31), c));
  // Diagonally near counts too (a disc, not a cross).
  PlanningImage diag = table_image();
  raise(&diag, 10, 19, 25, 35, 0.05f);
  raise(&diag, 21, 30, 37, 45, 0.03f);  // 2 px right and 2 px down: 2.8 cm
  EXPECT_FALSE(on_isolated_item(find_item_blobs(diag, c), diag, grasp_across(9, 20), c));
  // Clearance 0: no condition.
  PlannerConfig any = c;
  any.move_clearance = 0;
  EXPECT_TRUE(on_isolated_item(find_item_blobs(near, any), near, grasp_across(9, 20), any));
}

TEST(GraspKlingbeilItemBlobs, SpecksAndLowBumpsAreNoItems) {
  PlanningImage img = table_image();
  raise(&img, 10, 19, 25, 35, 0.05f);
  raise(&img, 21, 21, 30, 30, 0.05f);   // one pixel = 1 cm^2 < min_blob_area
  raise(&img, 40, 50, 10, 20, 0.005f);  // 5 mm high: under min_item_height
  const PlannerConfig c;
  const ItemBlobs b = find_item_blobs(img, c);
  EXPECT_EQ(b.count, 1);
  EXPECT_EQ(b.label[30 * 60 + 21], 0);
  EXPECT_TRUE(on_isolated_item(b, img, grasp_across(9, 20), c));
  PlannerConfig small = c;
  small.min_blob_area = 0;
  EXPECT_EQ(find_item_blobs(img, small).count, 2);
}

TEST(GraspKlingbeilItemBlobs, AnElongatedBlobHasALongAxis) {
  // A 30 x 8 cm bar turned 20 deg, and a 12 x 12 cm square.
  PlanningImage img = table_image();
  const double a = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) {
      const Eigen::Vector2d p((u - 20.0) / 100.0, (v - 15.0) / 100.0);
      if (std::abs(p.dot(along)) <= 0.15 && std::abs(p.dot(across)) <= 0.04)
        img.xyz[3 * (static_cast<size_t>(v) * 60 + u) + 2] = 0.95f;
    }
  raise(&img, 42, 53, 42, 53, 0.05f);
  const PlannerConfig c;
  const ItemBlobs b = find_item_blobs(img, c);
  ASSERT_EQ(b.count, 2);
  const int bar = b.label[15 * 60 + 20], square = b.label[47 * 60 + 47];
  ASSERT_GT(bar, 0);
  ASSERT_GT(square, 0);
  const std::optional<Eigen::Vector2d> axis = long_axis(b, bar, c);
  ASSERT_TRUE(axis.has_value());
  EXPECT_GT(std::abs(axis->dot(along)), std::cos(3.0 * std::numbers::pi / 180.0))
      << axis->transpose();
  EXPECT_FALSE(long_axis(b, square, c).has_value());
  PlannerConfig off = c;
  off.long_item_axis_ratio = 0;
  EXPECT_FALSE(long_axis(b, bar, off).has_value());
}

// A small blob across a never-measured gap is a part of its item (a bottle's
// neck seen apart from its body); across seen table it is a neighbour.
TEST(GraspKlingbeilItemBlobs, APartAcrossAHoleIsNoNeighbour) {
  const PlannerConfig c;
  PlanningImage img = table_image();
  raise(&img, 10, 24, 25, 35, 0.06f);  // the body, 150 cm^2
  raise(&img, 27, 30, 28, 32, 0.04f);  // 4 x 5 px of ~0.92 cm^2 at 4 cm up: 18 cm^2
  for (int v = 28; v <= 32; ++v)
    for (int u = 25; u <= 26; ++u) img.source[static_cast<size_t>(v) * 60 + u] = -1;
  const ItemBlobs b = find_item_blobs(img, c);
  // Not smaller than max_part_area (15 cm^2): a neighbour.
  EXPECT_EQ(b.count, 2);
  EXPECT_FALSE(on_isolated_item(b, img, grasp_across(9, 25), c));
  raise(&img, 29, 30, 28, 32, 0.0f);  // the neck 2 x 5 px: 9 cm^2
  const ItemBlobs parts = find_item_blobs(img, c);
  EXPECT_EQ(parts.count, 1);
  EXPECT_TRUE(parts.lone());
  EXPECT_TRUE(on_isolated_item(parts, img, grasp_across(9, 25), c));
  EXPECT_EQ(parts.label[30 * 60 + 27], parts.label[30 * 60 + 15]);
  // The gap seen (table measured between them): a neighbour.
  for (int v = 28; v <= 32; ++v) img.source[static_cast<size_t>(v) * 60 + 25] = 0;
  const ItemBlobs seen = find_item_blobs(img, c);
  EXPECT_EQ(seen.count, 2);
  EXPECT_FALSE(on_isolated_item(seen, img, grasp_across(9, 25), c));
  PlannerConfig never = c;
  never.max_part_area = 0;
  for (int v = 28; v <= 32; ++v) img.source[static_cast<size_t>(v) * 60 + 25] = -1;
  EXPECT_EQ(find_item_blobs(img, never).count, 2);
}

TEST(GraspKlingbeilItemBlobs, WithoutATableNothingIsKnown) {
  PlanningImage img = table_image();
  raise(&img, 10, 19, 25, 35, 0.05f);
  img.plane_d = std::numeric_limits<float>::quiet_NaN();
  const PlannerConfig c;
  const ItemBlobs b = find_item_blobs(img, c);
  EXPECT_FALSE(b.known);
  EXPECT_FALSE(b.lone());
  EXPECT_FALSE(on_isolated_item(b, img, grasp_across(9, 20), c));
  PlannerConfig any = c;
  any.move_clearance = 0;
  EXPECT_TRUE(on_isolated_item(b, img, grasp_across(9, 20), any));
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
