// The virtual top-down view, and planning in it, on analytic frames.
#include "top_down_view.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "planner.h"
#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

using testing::render;
using testing::SceneBox;
using testing::SyntheticFrame;

// The head-camera geometry of the simulator: 43 deg from straight down.
constexpr double kTilt = 43.0;

TopDownView top_down_of(const SyntheticFrame& f) {
  return render_top_down(f.xyz.data(), f.width, f.height, f.world_from_camera, f.intrinsics,
                         PlannerConfig{});
}

Eigen::Vector3d world_point(const TopDownView& v, int u, int row) {
  return v.pose * v.point(u, row).cast<double>();
}

// The pixel of the top-down view that looks at world (x, y).
std::pair<int, int> pixel_of(const TopDownView& v, double x, double y) {
  const Eigen::Vector3d c = v.pose.inverse() * Eigen::Vector3d(x, y, 0);
  return {static_cast<int>(std::lround(v.intrinsics.fx * c.x() / c.z() + v.intrinsics.cx)),
          static_cast<int>(std::lround(v.intrinsics.fy * c.y() / c.z() + v.intrinsics.cy))};
}

TEST(GraspKlingbeilTopDownView, LooksStraightDownAndSeesTheTableFlat) {
  const SyntheticFrame f = render(0.9, kTilt, std::nullopt, std::nullopt);
  const TopDownView v = top_down_of(f);
  EXPECT_NEAR(v.pose.linear().col(2).z(), -1.0, 1e-12);
  EXPECT_NEAR(v.pose.linear().determinant(), 1.0, 1e-9);
  // The oblique camera's footprint is a trapezoid, sampled sparsely far away.
  ASSERT_GT(v.seen_pixels, v.width * v.height / 3);
  int checked = 0;
  for (int row = 0; row < v.height; row += 7)
    for (int u = 0; u < v.width; u += 7) {
      if (std::isnan(v.point(u, row).z())) continue;
      EXPECT_NEAR(world_point(v, u, row).z(), 0.0, 1e-4) << "pixel " << u << "," << row;
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

TEST(GraspKlingbeilTopDownView, BoxTopIsSeenAndItsShadowIsLeftUnknown) {
  // The camera sits at negative world y, so the box hides the table behind it (+y).
  const SyntheticFrame f = render(0.9, kTilt, SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  const TopDownView v = top_down_of(f);
  const auto [u_top, v_top] = pixel_of(v, 0.0, 0.0);
  ASSERT_FALSE(std::isnan(v.point(u_top, v_top).z()));
  EXPECT_NEAR(world_point(v, u_top, v_top).z(), 0.10, 2e-3);
  // The shadow reaches 0.10 * tan(43 deg) = 9.3 cm past the far face.
  const auto [u_sh, v_sh] = pixel_of(v, 0.0, 0.025 + 0.05);
  EXPECT_TRUE(std::isnan(v.point(u_sh, v_sh).z()));
  const auto [u_far, v_far] = pixel_of(v, 0.0, 0.025 + 0.12);
  ASSERT_FALSE(std::isnan(v.point(u_far, v_far).z()));
  EXPECT_NEAR(world_point(v, u_far, v_far).z(), 0.0, 2e-3);
}

TEST(GraspKlingbeilTopDownView, ThrowsWithoutEnoughPoints) {
  SyntheticFrame f = render(0.9, kTilt, std::nullopt, std::nullopt);
  for (float& x : f.xyz) x = std::nanf("");
  EXPECT_THROW(top_down_of(f), std::invalid_argument);
}

// From the oblique camera the 5 cm side of this box can only be closed on in the
// camera's vertical plane (5 % held in robot_sim); from above it is a level grasp
// with the hand coming straight down, fingers beside the two long faces.
TEST(GraspKlingbeilPlanner, TopDownViewGraspsComeStraightDownAndCloseLevel) {
  const SyntheticFrame f = render(0.9, kTilt, SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  PlannerConfig c;
  c.approach_view = "top_down";
  // J_G's choice across the 5 cm side (by default a grasp clear of the box's
  // shadow ranks first: planner_test AGraspClearOfTheUnseenSpaceRanksFirst).
  c.rank_clear_of_unseen = false;
  Planner planner(c);
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  const std::vector<Grasp> grasps = planner.plan(view);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_EQ(g.view, GraspView::kTopDown);
  EXPECT_LT(g.approach.z(), -0.99) << "approach " << g.approach.transpose();
  EXPECT_GT(std::abs(g.closing.y()), 0.95) << "closing " << g.closing.transpose();
  EXPECT_NEAR(g.spread, 0.05, 0.012);
  EXPECT_LT(g.position.z(), 0.10);
  EXPECT_GT(g.position.z(), 0.10 - c.max_grasp_depth);
  EXPECT_TRUE(g.collision_free) << "points in finger, finger, palm: " << g.points_in_boxes[0] << " "
                                << g.points_in_boxes[1] << " " << g.points_in_boxes[2];
  // contact_px are pixels of the input frame, not of the virtual view.
  for (const auto& px : g.contact_px)
    EXPECT_GE(f.label_at(px[0], px[1]), 0) << px[0] << "," << px[1];
  EXPECT_GT(planner.last_report().top_down_pixels, 0);

  // A frame without a pose and the support plane off has no table to look down
  // on: the camera view only. With the plane found in the frame it looks down.
  PlannerConfig off = c;
  off.support_plane = "off";
  Planner from_file(off);
  for (const Grasp& h : from_file.plan(f.view())) EXPECT_EQ(h.view, GraspView::kCamera);
  Planner with_plane(c);
  const std::vector<Grasp> found = with_plane.plan(f.view());
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found.front().view, GraspView::kTopDown);
  EXPECT_TRUE(with_plane.last_report().plane_estimated);
}

// Closings come out near the search angles: with 4 of them a bar turned 20 deg
// is closed 20-25 deg off square (on a lying 66 mm bottle: 71 mm, and the pads
// twist it as they square up: ROTATED). top_down_search_angles_deg: 8 angles.
TEST(GraspKlingbeilPlanner, ABarTurnedBetweenTheSearchAnglesIsClosedNearlySquare) {
  const double yaw = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d across(-std::sin(yaw), std::cos(yaw));
  const SyntheticFrame f =
      render(0.9, kTilt, SceneBox{{0, 0, 0.066}, {0.20, 0.066}, 20.0}, std::nullopt);
  PlannerConfig c;
  c.approach_view = "top_down";
  c.top_down_search_angles_deg = {0, 22.5, 45, 67.5, 90, 112.5, 135, 157.5};
  Planner planner(c);
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  const std::vector<Grasp> grasps = planner.plan(view);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_EQ(g.view, GraspView::kTopDown);
  EXPECT_GT(std::abs(g.closing.head<2>().normalized().dot(across)),
            std::cos(12.0 * std::numbers::pi / 180.0))
      << "closing " << g.closing.transpose() << " search angle " << g.search_angle_deg;
  EXPECT_LT(g.spread, 0.066 / std::cos(12.0 * std::numbers::pi / 180.0) + 0.012);
  // With the camera view's 4 angles (the default for more than one item) and
  // no squaring, the closing is 20 deg or more off.
  PlannerConfig four = c;
  four.top_down_search_angles_deg.clear();
  four.lone_item_search_angles_deg.clear();
  four.align_closing = four.slide_to_weight = false;
  Planner before(four);
  const std::vector<Grasp> old = before.plan(view);
  ASSERT_FALSE(old.empty());
  EXPECT_LT(std::abs(old.front().closing.head<2>().normalized().dot(across)),
            std::cos(15.0 * std::numbers::pi / 180.0));
}

// A flat planning image 1 m away, 1 cm per pixel; columns from `unseen_from` on,
// `unseen_width` wide, were never measured.
PlanningImage image_with_unseen_columns(int unseen_from, int unseen_width) {
  PlanningImage img = testing::flat_planning_image();
  for (int v = 0; v < 60; ++v)
    for (int u = unseen_from; u < std::min(60, unseen_from + unseen_width); ++u)
      img.source[static_cast<size_t>(v) * 60 + u] = -1;
  return img;
}

// Contacts on pixels 20 and 34 of row 30, closing along +x.
RobustGrasp grasp_across_columns() {
  RobustGrasp g;
  g.contact[0] = {(20 - 29.5) / 100.0, 0.005, 1.0};
  g.contact[1] = {(34 - 29.5) / 100.0, 0.005, 1.0};
  g.position = 0.5 * (g.contact[0] + g.contact[1]);
  g.spread = 0.14;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = Eigen::Vector3d::UnitX();
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitX());
  return g;
}

TEST(GraspKlingbeilTopDownView, ContactBesideAShadowGetsMoreRoom) {
  PlannerConfig c;
  c.max_spread = 0.3;
  c.unseen_contact_margin = 0.03;
  RobustGrasp g = grasp_across_columns();
  widen_toward_unseen(image_with_unseen_columns(35, 10), c, &g);
  EXPECT_NEAR(g.contact[1].x(), (34 - 29.5) / 100.0 + 0.03, 1e-12);
  EXPECT_NEAR(g.contact[0].x(), (20 - 29.5) / 100.0, 1e-12) << "the measured side stays";
  EXPECT_NEAR(g.spread, 0.17, 1e-12);
  EXPECT_NEAR(g.position.x(), 0.5 * (g.contact[0].x() + g.contact[1].x()), 1e-12);

  // The margin never takes the spread past max_spread.
  c.max_spread = 0.15;
  RobustGrasp capped = grasp_across_columns();
  widen_toward_unseen(image_with_unseen_columns(35, 10), c, &capped);
  EXPECT_NEAR(capped.spread, 0.15, 1e-12);
}

TEST(GraspKlingbeilTopDownView, SliverOrFarShadowLeavesTheContact) {
  PlannerConfig c;
  c.max_spread = 0.3;
  c.unseen_contact_margin = 0.03;
  for (const auto& [from, width] : {std::pair{35, 1}, std::pair{38, 10}}) {
    RobustGrasp g = grasp_across_columns();
    widen_toward_unseen(image_with_unseen_columns(from, width), c, &g);
    EXPECT_NEAR(g.spread, 0.14, 1e-12) << "unseen columns " << from << " + " << width;
  }
}

// A bottle lying along x in a flat planning image 1 m below the view, 1 cm per
// pixel: a 7 cm wide body 6 cm above the contacts' level from column 10 to 24,
// a 3 cm neck 2 cm above it from column 25 to 34 (the table is 2 cm below it).
PlanningImage image_of_lying_bottle() {
  PlanningImage img = image_with_unseen_columns(0, 0);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 60; ++u) {
      const size_t i = static_cast<size_t>(v) * 60 + u;
      float above = -0.02f;
      if (u >= 10 && u <= 24 && std::abs(v - 30) <= 3) above = 0.06f;
      if (u >= 25 && u <= 34 && std::abs(v - 30) <= 1) above = 0.02f;
      img.xyz[3 * i + 2] = 1.f - above;
    }
  return img;
}

// A top-down grasp at column u of row 30 closing across the bottle (along y),
// the pads' width axis along x.
RobustGrasp grasp_across_bottle_at(double u) {
  RobustGrasp g;
  const double x = (u - 29.5) / 100.0;
  g.contact[0] = {x, (26.5 - 29.5) / 100.0, 1.0};
  g.contact[1] = {x, (33.5 - 29.5) / 100.0, 1.0};
  g.position = 0.5 * (g.contact[0] + g.contact[1]);
  g.spread = 0.07;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = Eigen::Vector3d::UnitY();
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitY());
  return g;
}

TEST(GraspKlingbeilTopDownView, CentreOffsetIsMeasuredFromTheWeightNotTheExtent) {
  const PlanningImage img = image_of_lying_bottle();
  // Sections: body 15 columns x 7 cm x 6 cm, neck 10 x 3 x 2; centroid at column
  // (15 * 42 * 17 + 10 * 6 * 29.5) / (15 * 42 + 10 * 6) = 18.09; the extent's
  // middle is column 22.
  const double centroid_u = (15 * 42 * 17 + 10 * 6 * 29.5) / (15.0 * 42 + 10 * 6);
  EXPECT_NEAR(centre_offset(img, grasp_across_bottle_at(22.0)), (22.0 - centroid_u) / 100.0, 0.004)
      << "the extent's middle lies toward the neck, off the weight";
  EXPECT_LT(centre_offset(img, grasp_across_bottle_at(18.0)), 0.004);
  // A box (equal sections) has its weight in its extent's middle.
  PlanningImage box = image_with_unseen_columns(0, 0);
  for (int v = 27; v <= 33; ++v)
    for (int u = 10; u <= 34; ++u) box.xyz[3 * (static_cast<size_t>(v) * 60 + u) + 2] = 0.95f;
  EXPECT_LT(centre_offset(box, grasp_across_bottle_at(22.0)), 0.004);
  EXPECT_NEAR(centre_offset(box, grasp_across_bottle_at(14.0)), 0.08, 0.004);
}

// The camera never measured what lies behind an item's far end; hole filling
// makes it item-high there. It joins the item but weighs nothing.
TEST(GraspKlingbeilTopDownView, TheNeverMeasuredDoesNotWeigh) {
  PlanningImage img = image_of_lying_bottle();
  const double measured = centre_offset(img, grasp_across_bottle_at(18.0));
  for (int v = 27; v <= 33; ++v)
    for (int u = 3; u <= 9; ++u) {  // a filled shadow beyond the body's end
      const size_t i = static_cast<size_t>(v) * 60 + u;
      img.xyz[3 * i + 2] = 1.f - 0.06f;
      img.source[i] = -1;
    }
  EXPECT_NEAR(centre_offset(img, grasp_across_bottle_at(18.0)), measured, 1e-9);
}

TEST(GraspKlingbeilTopDownView, GraspSlidesOntoTheWeightWhereTheItemIsAsWide) {
  const PlanningImage img = image_of_lying_bottle();
  const double centroid_x = ((15 * 42 * 17 + 10 * 6 * 29.5) / (15.0 * 42 + 10 * 6) - 29.5) / 100.0;
  RobustGrasp g = grasp_across_bottle_at(22.0);
  ASSERT_TRUE(slide_to_weight(img, PlannerConfig{}, &g));
  EXPECT_NEAR(g.position.x(), centroid_x, 0.004);
  EXPECT_NEAR(g.contact[0].x(), g.position.x(), 1e-12);
  EXPECT_NEAR(g.spread, 0.07, 1e-12);
  // Toward the neck the item is narrower than under the grasp: it stays.
  PlanningImage neck_heavy = img;
  for (int v = 0; v < 60; ++v)
    for (int u = 25; u <= 34; ++u)
      if (std::abs(v - 30) <= 1) neck_heavy.xyz[3 * (static_cast<size_t>(v) * 60 + u) + 2] = 0.5f;
  RobustGrasp h = grasp_across_bottle_at(22.0);
  EXPECT_FALSE(slide_to_weight(neck_heavy, PlannerConfig{}, &h));
  EXPECT_NEAR(h.position.x(), (22.0 - 29.5) / 100.0, 1e-12);
}

// 200 x 200 px, 2 mm per pixel at 1 m: a bar 6 x 30 cm, 7 cm above the background,
// lying along `along`.
PlanningImage bar_image(const Eigen::Vector2d& along, const Eigen::Vector2d& across) {
  return testing::downward_planning_image(200, 500, [&](const Eigen::Vector2d& p) {
    const bool on_bar = std::abs(p.dot(across)) <= 0.03 && std::abs(p.dot(along)) <= 0.15;
    return on_bar ? 0.95f : 1.02f;
  });
}

// A top-down grasp at the image centre, 1 m away, its contacts `half_spread`
// to either side along y (the columns), closing along y.
RobustGrasp grasp_closing_along_y(double half_spread) {
  RobustGrasp g;
  g.contact[0] = {0, -half_spread, 1.0};
  g.contact[1] = {0, half_spread, 1.0};
  g.position = {0, 0, 1.0};
  g.spread = 2 * half_spread;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = Eigen::Vector3d::UnitY();
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d::UnitY());
  return g;
}

// A 6 cm wide bar 5 cm above the contacts' level, its long axis 20 deg off the
// image's rows, under a grasp closing along the columns (the search line's
// direction): the grasp turns square to the bar.
TEST(GraspKlingbeilTopDownView, ClosingTurnsSquareToTheItem) {
  const double a = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  const PlanningImage img = bar_image(along, across);
  RobustGrasp g = grasp_closing_along_y(0.032);
  PlannerConfig c;
  ASSERT_TRUE(align_closing(img, c, &g));
  const Eigen::Vector2d closing = g.rotation.col(1).head<2>();
  EXPECT_GT(std::abs(closing.dot(across)), std::cos(4.0 * std::numbers::pi / 180.0))
      << "closing " << closing.transpose();
  EXPECT_NEAR(g.rotation.col(1).z(), 0.0, 1e-12);
  EXPECT_NEAR(g.rotation.col(2).dot(g.rotation.col(1)), 0.0, 1e-12);
  EXPECT_LT(g.spread, 0.064) << "square across, the bar is narrower";
  EXPECT_LE(g.spread, c.max_spread);
  // Square already: nothing to turn.
  RobustGrasp square = g;
  EXPECT_FALSE(align_closing(img, c, &square));
}

// Told the direction to close along (a long item's axis normal), the grasp
// turns exactly to it if that is within 35 deg, keeping each contact's
// distance beyond the item's edge; farther off it stays.
TEST(GraspKlingbeilTopDownView, ClosingTurnsToAGivenDirection) {
  const double a = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  const PlanningImage img = bar_image(along, across);
  RobustGrasp g = grasp_closing_along_y(0.035);
  const PlannerConfig c;
  RobustGrasp turned = g;
  const Eigen::Vector2d target = -across;  // the line matters, not its sign
  ASSERT_TRUE(align_closing(img, c, &turned, &target));
  EXPECT_GT(std::abs(turned.rotation.col(1).head<2>().dot(across)), std::cos(0.01))
      << turned.rotation.col(1).transpose();
  EXPECT_NEAR(turned.rotation.col(1).z(), 0.0, 1e-12);
  // The contacts stay outside the bar (6 cm across), beyond its edges.
  EXPECT_GT(turned.spread, 0.06);
  EXPECT_LE(turned.spread, c.max_spread);
  const Eigen::Vector2d far(std::cos(50.0 * std::numbers::pi / 180.0),
                            std::sin(50.0 * std::numbers::pi / 180.0));
  RobustGrasp stays = g;
  EXPECT_FALSE(align_closing(img, c, &stays, &far));
  EXPECT_EQ(stays.rotation, g.rotation);
}

TEST(GraspKlingbeilConfig, ApproachViewIsAConfigKey) {
  EXPECT_EQ(config_from_json(R"({"approach_view": "camera"})").approach_view, "camera");
  EXPECT_THROW(config_from_json(R"({"approach_view": "sideways"})"), std::invalid_argument);
  EXPECT_THROW(config_from_json(R"({"approach_view": 1})"), std::invalid_argument);
}

// A top-down image, 9 x 9, of a surface at depth 0.70 m with the pixels of
// `deep` at 0.90 m (20 cm further: the table under a cap).
PlanningImage flat_image_with(const std::vector<std::pair<int, int>>& deep) {
  PlanningImage img;
  img.width = img.height = 9;
  img.intrinsics = {262.5, 262.5, 4, 4};
  img.xyz.assign(3 * 81, 0.f);
  img.source.assign(81, 0);
  for (int i = 0; i < 81; ++i) {
    img.xyz[3 * i + 2] = 0.70f;
    img.source[i] = i;
  }
  for (const auto& [u, v] : deep) img.xyz[3 * (v * 9 + u) + 2] = 0.90f;
  return img;
}

// A pixel showing the table through a gap in a cap's top is made unmeasured
// (for the hole filling to close), also in a gap two pixels wide; the table
// beside an edge, and a hole three pixels across, stay.
TEST(GraspKlingbeilTopDownView, WhatShowsThroughAGapInASurfaceIsDropped) {
  const PlannerConfig c;
  PlanningImage gap = flat_image_with({{4, 4}});
  EXPECT_EQ(drop_see_through(gap, c), 1);
  EXPECT_FALSE(gap.valid(4 * 9 + 4));
  EXPECT_EQ(gap.source[4 * 9 + 4], -1);
  std::vector<std::pair<int, int>> half;
  for (int v = 0; v < 9; ++v)
    for (int u = 5; u < 9; ++u) half.push_back({u, v});
  PlanningImage edge = flat_image_with(half);
  EXPECT_EQ(drop_see_through(edge, c), 0);
  PlanningImage two = flat_image_with({{4, 4}, {5, 4}});
  EXPECT_EQ(drop_see_through(two, c), 2);
  std::vector<std::pair<int, int>> hole;
  for (int v = 3; v < 6; ++v)
    for (int u = 3; u < 6; ++u) hole.push_back({u, v});
  PlanningImage wide = flat_image_with(hole);
  EXPECT_EQ(drop_see_through(wide, c), 0);
}

// The cap of a standing bottle, 28 mm across, is narrower than two planar
// grasps a pad apart (33 mm): the paper's pairs find no grasp on it from
// above, pairs top_down_narrow_pair_spacing apart close across it, their
// fingertips above the 50 mm shoulder it stands on (45 mm below its top: the
// palm would meet the cap in a grasp on the shoulder's rim).
TEST(GraspKlingbeilPlanner, ACapNarrowerThanThePadsIsGraspedFromAbove) {
  const testing::SceneCylinder cap{{0.0, 0.0}, 0.014, 0.11};
  const SceneBox shoulder{{0, 0, 0.065}, {0.05, 0.05}};
  const SyntheticFrame f = render(0.9, kTilt, shoulder, cap);
  PlannerConfig c;
  c.approach_view = "top_down";
  auto on_cap = [&](const Grasp& g) {
    return g.collision_free && std::hypot(g.position.x(), g.position.y()) < 0.006 &&
           g.spread < 0.04 && g.position.z() > 0.065;
  };
  auto plan = [&](const PlannerConfig& cc) {
    Planner planner(cc);
    DepthFrameView view = f.view();
    view.camera_pose = f.world_from_camera;
    return planner.plan(view);
  };
  const std::vector<Grasp> grasps = plan(c);
  ASSERT_TRUE(std::any_of(grasps.begin(), grasps.end(), on_cap));
  for (const Grasp& g : grasps) {
    if (!on_cap(g)) continue;
    // The fingertips above the shoulder's top.
    EXPECT_GT(g.position.z() - c.tip_overshoot, 0.065 + 0.001)
        << "at " << g.position.transpose() << " contacts " << g.contact[0].transpose() << " | "
        << g.contact[1].transpose();
  }
  c.top_down_narrow_pair_spacing = 0;
  for (const Grasp& g : plan(c)) EXPECT_FALSE(on_cap(g)) << "at " << g.position.transpose();
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
