// Squaring and centring a top-down grasp between its item's measured edges.
#include "edge_fit.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "planner.h"
#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// 200 x 200 px, 2 mm per pixel at 1 m, straight down: a box top `size` (along
// its own x, y) at depth 0.962 (38 mm above the table at 1.0), turned `yaw_deg`,
// centred `centre_y` from the image centre along its y.
PlanningImage box_image(const Eigen::Vector2d& size, double yaw_deg, double centre_y = 0) {
  const Eigen::Vector2d ax(std::cos(yaw_deg * kDeg), std::sin(yaw_deg * kDeg)), ay(-ax.y(), ax.x());
  return testing::downward_planning_image(200, 500, [&](const Eigen::Vector2d& r) {
    // The ray through the pixel meets the box top at z = 0.962.
    const bool on_box = std::abs(r.dot(ax) * 0.962) <= 0.5 * size.x() &&
                        std::abs(r.dot(ay) * 0.962 - centre_y) <= 0.5 * size.y();
    return on_box ? 0.962f : 1.0f;
  });
}

// A top-down grasp centred at (x, y), contacts at depth 0.985 (15 mm above the
// table), closing along `closing_deg` from the image's x axis, `spread` wide.
RobustGrasp grasp_at(double x, double y, double closing_deg, double spread) {
  RobustGrasp g;
  const Eigen::Vector3d closing(std::cos(closing_deg * kDeg), std::sin(closing_deg * kDeg), 0);
  g.position = {x, y, 0.985};
  g.contact[0] = g.position - 0.5 * spread * closing;
  g.contact[1] = g.position + 0.5 * spread * closing;
  g.spread = spread;
  g.grasp_depth = 0.023;
  g.rotation.col(0) = Eigen::Vector3d::UnitZ();
  g.rotation.col(1) = closing;
  g.rotation.col(2) = Eigen::Vector3d::UnitZ().cross(closing);
  return g;
}

// The Band-Aid box lying flat (95 x 80 mm), its 80 mm side along 90 deg + 8:
// a grasp closing along 90 deg (8 deg off square), 5 mm off the box's middle
// along the closing axis, turns square and moves onto the middle, its contacts
// on the box's edges.
TEST(GraspKlingbeilEdgeFit, AGraspNearlyAsWideAsTheHandIsSquaredAndCentred) {
  const PlanningImage img = box_image({0.095, 0.080}, 8.0);
  const Eigen::Vector2d across(-std::sin(8.0 * kDeg), std::cos(8.0 * kDeg));  // the 80 mm side
  RobustGrasp g = grasp_at(0.0, 0.005, 90.0, 0.082);
  const PlannerConfig c;
  ASSERT_TRUE(fit_between_edges(img, ItemBlobs{}, 0, c, &g));
  const Eigen::Vector2d closing = g.rotation.col(1).head<2>();
  EXPECT_GT(std::abs(closing.dot(across)), std::cos(1.0 * kDeg)) << closing.transpose();
  EXPECT_NEAR(g.rotation.col(1).z(), 0.0, 1e-12);
  EXPECT_NEAR(g.rotation.col(2).dot(g.rotation.col(1)), 0.0, 1e-12);
  EXPECT_NEAR(g.rotation.col(0).z(), 1.0, 1e-12);
  // Centred between the edges along the closing axis (to about a pixel).
  EXPECT_NEAR(g.position.head<2>().dot(across), 0.0, 0.0015);
  EXPECT_NEAR(g.spread, 0.080, 0.003);
  EXPECT_NEAR((g.contact[1] - g.contact[0]).norm(), g.spread, 1e-9);
  EXPECT_NEAR(g.contact[0].z(), 0.985, 1e-12);
  EXPECT_NEAR(g.contact[1].z(), 0.985, 1e-12);
  // The pads' strip: the box reaches about 40 mm to either side.
  const std::array<double, 2> e = extent_across_pads(img, ItemBlobs{}, 0, g, g.rotation.col(1), c);
  EXPECT_NEAR(e[0], -0.040, 0.002);
  EXPECT_NEAR(e[1], 0.040, 0.002);
  // Already square and centred: nothing to change.
  RobustGrasp again = g;
  EXPECT_FALSE(fit_between_edges(img, ItemBlobs{}, 0, c, &again));
}

// Off centre before the fit: the strip reaches 45 mm to one side, where the
// hand opened to 90 mm has its pad.
TEST(GraspKlingbeilEdgeFit, TheStripAcrossThePadsIsWhatTheHandMustClear) {
  const PlanningImage img = box_image({0.095, 0.080}, 0.0);
  const RobustGrasp g = grasp_at(0.0, 0.005, 90.0, 0.082);
  const std::array<double, 2> e =
      extent_across_pads(img, ItemBlobs{}, 0, g, g.rotation.col(1), PlannerConfig{});
  EXPECT_NEAR(e[0], -0.045, 0.002);
  EXPECT_NEAR(e[1], 0.035, 0.002);
  // Below the fingertips nothing counts: a grasp whose contacts stand above
  // the box top sees nothing to clear.
  RobustGrasp high = g;
  for (Eigen::Vector3d& p : high.contact) p.z() = 0.95;
  high.position.z() = 0.95;
  const std::array<double, 2> none =
      extent_across_pads(img, ItemBlobs{}, 0, high, high.rotation.col(1), PlannerConfig{});
  EXPECT_EQ(none[0], 0.0);
  EXPECT_EQ(none[1], 0.0);
}

// Where the hand opens edge_fit_clearance past both contacts the grasp stays
// as planned; with the key at 0 always; and a fit leaving the open hand less
// than edge_fit_min_room outside the contacts is refused.
TEST(GraspKlingbeilEdgeFit, OnlyAGraspTheHandBarelyClearsIsFitted) {
  const PlanningImage narrow = box_image({0.095, 0.060}, 8.0);
  const PlannerConfig c;
  RobustGrasp roomy = grasp_at(0.0, 0.004, 90.0, 0.062);
  ASSERT_LE(roomy.spread + 2 * c.edge_fit_clearance, c.max_opening);
  const RobustGrasp before = roomy;
  EXPECT_FALSE(fit_between_edges(narrow, ItemBlobs{}, 0, c, &roomy));
  EXPECT_EQ(roomy.position, before.position);

  const PlanningImage img = box_image({0.095, 0.080}, 8.0);
  PlannerConfig off = c;
  off.edge_fit_clearance = 0;
  RobustGrasp g = grasp_at(0.0, 0.005, 90.0, 0.082);
  EXPECT_FALSE(fit_between_edges(img, ItemBlobs{}, 0, off, &g));
  EXPECT_EQ(g.rotation, grasp_at(0.0, 0.005, 90.0, 0.082).rotation);

  // Up to 2 mm (edge_fit_min_room) inside the fully open hand's 90 mm: 86 mm
  // (84.7 mm between the outermost pixels) is wider than s_max (83 mm) but
  // fits; 88 mm does not.
  const PlanningImage wider = box_image({0.095, 0.086}, 0.0, 0.001);
  RobustGrasp v = grasp_at(0.0, 0.004, 90.0, 0.082);
  EXPECT_TRUE(fit_between_edges(wider, ItemBlobs{}, 0, c, &v));
  EXPECT_GT(v.spread, c.max_spread);
  EXPECT_NEAR(v.position.y(), 0.001, 0.0015);
  const PlanningImage wide = box_image({0.095, 0.088}, 0.0);
  RobustGrasp w = grasp_at(0.0, 0.0, 90.0, 0.082);
  EXPECT_FALSE(fit_between_edges(wide, ItemBlobs{}, 0, c, &w))
      << "88 mm + 2 x 2 mm > 90 mm: " << w.spread;
}

// A cylinder of radius 41 mm lying along the image's x axis on the table at
// depth 1.0, seen whole from straight above.
PlanningImage lying_cylinder_image(double r) {
  PlanningImage img = box_image({0.0, 0.0}, 0.0);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const Eigen::Vector2d ray((u - 99.5) / 500.0, (v - 99.5) / 500.0);
      const double y = ray.y() * (1.0 - r);  // about where the ray meets the top
      if (std::abs(ray.x()) > 0.1 || std::abs(y) >= r) continue;
      const float z = static_cast<float>(1.0 - r - std::sqrt(r * r - y * y));
      float* q = &img.xyz[3 * (static_cast<size_t>(v) * img.width + u)];
      q[0] = static_cast<float>(ray.x() * z);
      q[1] = static_cast<float>(ray.y() * z);
      q[2] = z;
    }
  return img;
}

// Seen from a 47 deg camera a lying cylinder's far edge is its silhouette,
// below its top and short of its flank: a top that falls away toward the
// edges is left as planned (edge_fit_max_drop).
TEST(GraspKlingbeilEdgeFit, ATopFallingAwayTowardAnEdgeIsNotFitted) {
  const PlanningImage img = lying_cylinder_image(0.041);
  RobustGrasp g = grasp_at(0.0, 0.004, 90.0, 0.082);
  g.contact[0].z() = g.contact[1].z() = g.position.z() = 0.97;  // 30 mm above the table
  const PlannerConfig c;
  const RobustGrasp before = g;
  EXPECT_FALSE(fit_between_edges(img, ItemBlobs{}, 0, c, &g));
  EXPECT_EQ(g.position, before.position);
  PlannerConfig any_top = c;
  any_top.edge_fit_max_drop = 0.05;
  EXPECT_TRUE(fit_between_edges(img, ItemBlobs{}, 0, any_top, &g));
}

// A box 100 x 85 x 38 mm, its 85 mm side toward the simulator's head camera
// (43 deg from straight down; measured about 80 mm across from above): the
// grasp from above closes across the 85 mm side, centred between the box's
// edges, though the far finger then stands in the box's own shadow. Keeping
// fits out of the unseen space, or without the fit, the grasp stays off the
// middle toward the camera, its near pad a few millimetres from the box.
TEST(GraspKlingbeilEdgeFit, ABoxNearlyAsWideAsTheHandIsGraspedBetweenItsEdges) {
  const testing::SyntheticFrame f = testing::render(
      0.9, 43.0, testing::SceneBox{{0.004, 0.003, 0.038}, {0.100, 0.085}}, std::nullopt);
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  auto first = [&](const PlannerConfig& c) {
    Planner planner(c);
    const std::vector<Grasp> grasps = planner.plan(view);
    EXPECT_FALSE(grasps.empty());
    return grasps.empty() ? Grasp{} : grasps.front();
  };
  PlannerConfig c;
  c.approach_view = "top_down";
  const Grasp g = first(c);
  EXPECT_EQ(g.view, GraspView::kTopDown);
  EXPECT_GT(std::abs(g.closing.y()), std::cos(1.0 * kDeg)) << g.closing.transpose();
  EXPECT_NEAR(g.position.y(), 0.003, 0.0015) << "spread " << g.spread;
  PlannerConfig out = c;
  out.edge_fit_stays_out_of_unseen = true;
  const Grasp h = first(out);
  EXPECT_GT(std::abs(h.position.y() - 0.003), 0.003) << "spread " << h.spread;
  PlannerConfig off = c;
  off.edge_fit_clearance = 0;
  const Grasp k = first(off);
  EXPECT_GT(std::abs(k.position.y() - 0.003), 0.003) << "spread " << k.spread;
}

// A box top 80 mm across whose near side a sensor's scatter frays: in every
// fourth pixel slice along the pads pixels stand up to 6 mm outside the side.
// The outermost pixels are 85 mm apart, the edge lines 80 mm; a grasp fitted
// between the lines is centred on the box, and the room is the lines'.
TEST(GraspKlingbeilEdgeFit, TheEdgeLinesLeaveOutAFewScatteredPixels) {
  auto frayed = [](double width) {
    return testing::downward_planning_image(200, 500, [width](const Eigen::Vector2d& r) {
      const double x = r.x() * 0.962, y = r.y() * 0.962;
      const int slice = static_cast<int>(std::floor(x / 0.002));
      const bool frayed_out = slice % 4 == 0 && y > 0.5 * width && y <= 0.5 * width + 0.006;
      const bool on_box = std::abs(x) <= 0.0475 && (std::abs(y) <= 0.5 * width || frayed_out);
      return on_box ? 0.962f : 1.0f;
    });
  };
  const PlanningImage img = frayed(0.080);
  const PlannerConfig c;
  const RobustGrasp g = grasp_at(0.0, 0.002, 90.0, 0.086);
  const std::array<double, 2> outer =
      extent_across_pads(img, ItemBlobs{}, 0, g, g.rotation.col(1), c);
  const std::array<double, 2> lines =
      edge_lines_across_pads(img, ItemBlobs{}, 0, g, g.rotation.col(1), c);
  EXPECT_NEAR(outer[1] - outer[0], 0.085, 0.002);
  EXPECT_NEAR(lines[0], -0.042, 0.0015);  // from the grasp's centre, 2 mm off the box's
  EXPECT_NEAR(lines[1], 0.038, 0.0015);
  RobustGrasp by_lines = g;
  ASSERT_TRUE(fit_between_edges(img, ItemBlobs{}, 0, c, &by_lines, EdgeMeasure::kEdgeLines));
  EXPECT_NEAR(by_lines.position.y(), 0.0, 0.001);
  EXPECT_NEAR(by_lines.spread, 0.080, 0.0025);
  RobustGrasp by_outer = g;
  ASSERT_TRUE(fit_between_edges(img, ItemBlobs{}, 0, c, &by_outer));
  EXPECT_GT(by_outer.position.y(), 0.0015);
  EXPECT_GT(by_outer.spread, c.max_spread);
  // Too little room outside the lines: no fit by them either.
  RobustGrasp wide = grasp_at(0.0, 0.0, 90.0, 0.088);
  PlannerConfig tight = c;
  tight.edge_fit_min_room = 0.006;
  EXPECT_FALSE(fit_between_edges(img, ItemBlobs{}, 0, tight, &wide, EdgeMeasure::kEdgeLines));
  tight.edge_fit_min_room = 0.005;
  EXPECT_TRUE(fit_between_edges(img, ItemBlobs{}, 0, tight, &wide, EdgeMeasure::kEdgeLines));
}

// The planner on a box lying flat 83 mm across (s_max itself) with that side
// toward the simulator's head camera (0.62 m up, 43 deg), measured with
// robot_sim's sensor noise (testing::SensorNoise, seed 2): the near face's
// scatter and the contacts slid down the sides put its outermost pixels over
// s_max apart on every search line, so without the wide search there is no
// top-down grasp at all (robot_sim's 80 mm Band-Aid box measured 84-88 mm;
// this frame's sensor scatters less). With it the box is grasped across that
// side, centred between its edge lines.
TEST(GraspKlingbeilEdgeFit, ABoxWiderThanSmaxByItsOutermostPixelsIsGraspedBetweenItsEdgeLines) {
  testing::SensorNoise noise;
  noise.seed = 2;
  const testing::SyntheticFrame f =
      testing::render(0.62, 43.0, testing::SceneBox{{0.004, 0.003, 0.038}, {0.095, 0.083}, 2.5},
                      std::nullopt, std::nullopt, noise);
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  PlannerConfig c;
  c.approach_view = "top_down";
  PlannerConfig off = c;
  off.edge_fit_max_outer_spread = 0;
  Planner without(off);
  EXPECT_TRUE(without.plan(view).empty());
  EXPECT_EQ(without.last_report().wide_searches, 0);
  Planner planner(c);
  const std::vector<Grasp> grasps = planner.plan(view);
  ASSERT_FALSE(grasps.empty());
  EXPECT_EQ(planner.last_report().wide_searches, 1);
  EXPECT_GE(planner.last_report().wide_fitted, 1);
  const Grasp& g = grasps.front();
  EXPECT_EQ(g.view, GraspView::kTopDown);
  EXPECT_TRUE(g.collision_free);
  // Across the 83 mm side (world y, turned 2.5 deg), within 1.5 mm of its middle.
  const Eigen::Vector2d across(-std::sin(2.5 * kDeg), std::cos(2.5 * kDeg));
  EXPECT_GT(std::abs(g.closing.head<2>().dot(across)), std::cos(3.0 * kDeg))
      << g.closing.transpose();
  EXPECT_NEAR((g.position.head<2>() - Eigen::Vector2d(0.004, 0.003)).dot(across), 0.0, 0.0015)
      << "spread " << g.spread;
  EXPECT_LE(g.spread + 2 * c.edge_fit_min_room, c.max_opening);
}

TEST(GraspKlingbeilEdgeFit, TheKeysAreConfigKeys) {
  const PlannerConfig c =
      config_from_json(R"({"edge_fit_clearance": 0.004, "edge_fit_max_turn_deg": 5,
                           "edge_fit_max_drop": 0.01, "edge_fit_min_room": 0.003,
                           "edge_fit_stays_out_of_unseen": true,
                           "edge_fit_max_outer_spread": 0.085})");
  EXPECT_EQ(c.edge_fit_clearance, 0.004);
  EXPECT_EQ(c.edge_fit_max_turn_deg, 5.0);
  EXPECT_EQ(c.edge_fit_max_drop, 0.01);
  EXPECT_EQ(c.edge_fit_min_room, 0.003);
  EXPECT_TRUE(c.edge_fit_stays_out_of_unseen);
  EXPECT_EQ(c.edge_fit_max_outer_spread, 0.085);
  EXPECT_THROW(config_from_json(R"({"edge_fit_clearance": -0.01})"), std::invalid_argument);
  EXPECT_THROW(config_from_json(R"({"edge_fit_max_outer_spread": 0.1})"), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
