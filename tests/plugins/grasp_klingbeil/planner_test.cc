// The planner on analytic frames with known answers.
#include "planner.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

using testing::render;
using testing::SceneBox;
using testing::SceneCylinder;
using testing::SyntheticFrame;

std::vector<Grasp> plan_in_world(const SyntheticFrame& f, PlannerConfig c = {}) {
  Planner planner(c);
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  return planner.plan(view);
}

bool on_object(const SyntheticFrame& f, const Grasp& g) {
  return f.label_at(g.contact_px[0][0], g.contact_px[0][1]) == 1 &&
         f.label_at(g.contact_px[1][0], g.contact_px[1][1]) == 1;
}

// A 6 x 16 x 10 cm box: the hand must close across the 6 cm side, on the two
// long faces (normals -x and +x: opposed), and approach from above.
void expect_narrow_side_grasp(double tilt_deg) {
  const SyntheticFrame f = render(0.9, tilt_deg, SceneBox{{0, 0, 0.10}, {0.06, 0.16}}, std::nullopt);
  const std::vector<Grasp> grasps = plan_in_world(f);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_TRUE(on_object(f, g)) << "contacts " << g.contact[0].transpose() << " / " << g.contact[1].transpose()
                               << " at px " << g.contact_px[0][0] << "," << g.contact_px[0][1] << " / "
                               << g.contact_px[1][0] << "," << g.contact_px[1][1];
  EXPECT_GT(std::abs(g.closing.x()), 0.95) << "closing " << g.closing.transpose();
  EXPECT_LT(g.spread, PlannerConfig{}.max_spread);
  EXPECT_NEAR(g.spread, 0.06, 0.012);
  // Contacts on the faces x = -0.03 and x = +0.03, whose normals oppose.
  EXPECT_NEAR(std::abs(g.contact[0].x()), 0.03, 0.008);
  EXPECT_NEAR(std::abs(g.contact[1].x()), 0.03, 0.008);
  EXPECT_LT(g.contact[0].x() * g.contact[1].x(), 0.0);
  // Grasped below the top, above the table.
  EXPECT_LT(g.position.z(), 0.10);
  EXPECT_GT(g.position.z(), 0.10 - PlannerConfig{}.max_grasp_depth);
  EXPECT_NEAR(g.grasp_depth, PlannerConfig{}.desired_grasp_depth, 0.01);
  // Seen from straight above the hand comes straight down beside the faces. (From
  // an oblique camera the approach is oblique too and the palm may touch the
  // top: that is what the collision check is for, not asserted here.)
  if (tilt_deg == 0.0) {
    EXPECT_TRUE(g.collision_free) << "points in finger, finger, palm: " << g.points_in_boxes[0] << " "
                                  << g.points_in_boxes[1] << " " << g.points_in_boxes[2];
  }
  EXPECT_NEAR((g.pregrasp - g.position).norm(), PlannerConfig{}.pregrasp_distance, 1e-9);
  EXPECT_NEAR(g.approach.dot(g.closing), 0.0, 1e-9);
  EXPECT_NEAR(g.orientation.norm(), 1.0, 1e-9);
}

TEST(GraspKlingbeilPlanner, BoxFromAboveClosesAcrossNarrowSide) { expect_narrow_side_grasp(0.0); }
TEST(GraspKlingbeilPlanner, BoxFromObliqueCameraClosesAcrossNarrowSide) { expect_narrow_side_grasp(30.0); }

// A 7 x 5 x 10 cm box seen by a head camera 47 deg below the horizon (43 deg from
// straight down, tilted about world x). Closing across the 5 cm side (world y) lies
// in the camera's vertical plane, tilted ~45 deg out of the table plane: the
// planner prefers it on J_G alone (spread nearer s_des). With the pose known the
// closing axis must instead be level: across the 7 cm side, along world x.
TEST(GraspKlingbeilPlanner, TiltedCameraPoseMakesTheClosingAxisHorizontal) {
  const SyntheticFrame f = render(0.9, 43.0, SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  const double max_sin = std::sin(PlannerConfig{}.max_closing_tilt_deg * std::numbers::pi / 180.0);

  // The camera view only: the top-down view's grasps are level by construction.
  PlannerConfig camera;
  camera.approach_view = "camera";
  PlannerConfig off = camera;
  off.max_closing_tilt_deg = 90;
  const std::vector<Grasp> unconstrained = plan_in_world(f, off);
  ASSERT_FALSE(unconstrained.empty());
  EXPECT_GT(std::abs(unconstrained.front().closing.z()), max_sin)
      << "without the preference the best grasp should close in the camera's vertical plane; closing "
      << unconstrained.front().closing.transpose();

  const std::vector<Grasp> grasps = plan_in_world(f, camera);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_TRUE(g.closing_level);
  EXPECT_TRUE(on_object(f, g));
  EXPECT_LT(std::abs(g.closing.z()), max_sin) << "closing " << g.closing.transpose();
  EXPECT_GT(std::abs(g.closing.x()), 0.95) << "closing " << g.closing.transpose();
  EXPECT_NEAR(g.spread, 0.07, 0.012);
  // Level grasps come first, whatever their J_G.
  bool seen_tilted = false;
  for (const Grasp& h : grasps) {
    EXPECT_EQ(h.closing_level, std::abs(h.closing.z()) <= max_sin + 1e-9);
    if (!h.closing_level) seen_tilted = true;
    EXPECT_FALSE(seen_tilted && h.closing_level) << "a level grasp ranked after a tilted one";
  }

  // An identity pose (a frame from a file) with the support plane off means the
  // table is unknown: no preference.
  PlannerConfig unknown;
  unknown.support_plane = "off";
  Planner planner{unknown};
  const std::vector<Grasp> from_file = planner.plan(f.view());
  ASSERT_EQ(from_file.size(), unconstrained.size());
  for (size_t i = 0; i < from_file.size(); ++i) {
    EXPECT_TRUE(from_file[i].closing_level);
    EXPECT_DOUBLE_EQ(from_file[i].score, unconstrained[i].score);
  }
}

TEST(GraspKlingbeilConfig, MaxClosingTiltIsAConfigKey) {
  EXPECT_DOUBLE_EQ(config_from_json(R"({"max_closing_tilt_deg": 20})").max_closing_tilt_deg, 20.0);
  EXPECT_THROW(config_from_json(R"({"max_closing_tilt_deg": 95})"), std::invalid_argument);
}

TEST(GraspKlingbeilPlanner, CylinderIsGraspedAcrossItsAxis) {
  const SyntheticFrame f = render(0.9, 20.0, std::nullopt, SceneCylinder{{0.05, 0.02}, 0.03, 0.12});
  const std::vector<Grasp> grasps = plan_in_world(f);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_TRUE(on_object(f, g));
  EXPECT_NEAR(g.spread, 0.06, 0.012);
  EXPECT_LT(std::hypot(g.position.x() - 0.05, g.position.y() - 0.02), 0.015);
  for (const auto& c : g.contact) EXPECT_NEAR(std::hypot(c.x() - 0.05, c.y() - 0.02), 0.03, 0.01);
  EXPECT_TRUE(g.collision_free);
}

TEST(GraspKlingbeilPlanner, ObjectWiderThanMaxSpreadGetsNoGrasp) {
  const SyntheticFrame f = render(0.9, 20.0, SceneBox{{0, 0, 0.08}, {0.12, 0.20}}, std::nullopt);
  for (const Grasp& g : plan_in_world(f)) {
    EXPECT_FALSE(f.label_at(g.contact_px[0][0], g.contact_px[0][1]) == 1 ||
                 f.label_at(g.contact_px[1][0], g.contact_px[1][1]) == 1)
        << "grasp on the wide box, spread " << g.spread << " px " << g.contact_px[0][0] << "," << g.contact_px[0][1]
        << " " << g.contact_px[1][0] << "," << g.contact_px[1][1] << " angle " << g.search_angle_deg << " depth "
        << g.grasp_depth << " contacts " << g.contact[0].transpose() << " | " << g.contact[1].transpose();
  }
}

TEST(GraspKlingbeilPlanner, EmptyTableYieldsNoGrasp) {
  const SyntheticFrame f = render(0.9, 30.0, std::nullopt, std::nullopt);
  EXPECT_TRUE(plan_in_world(f).empty());
}

TEST(GraspKlingbeilPlanner, AllNaNFrameIsAClearError) {
  std::vector<float> xyz(3 * 64 * 48, std::numeric_limits<float>::quiet_NaN());
  Planner planner(PlannerConfig{});
  DepthFrameView view{64, 48, xyz.data(), {525, 525, 31.5, 23.5}, Eigen::Isometry3d::Identity()};
  try {
    planner.plan(view);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "depth frame has no valid depth in range");
  }
}

TEST(GraspKlingbeilPlanner, MalformedFramesAreClearErrors) {
  Planner planner(PlannerConfig{});
  std::vector<float> xyz(3 * 64 * 48, 1.0f);
  EXPECT_THROW(planner.plan({0, 48, xyz.data(), {525, 525, 31.5, 23.5}, {}}), std::invalid_argument);
  EXPECT_THROW(planner.plan({64, 48, nullptr, {525, 525, 31.5, 23.5}, {}}), std::invalid_argument);
  EXPECT_THROW(planner.plan({64, 48, xyz.data(), {0, 525, 31.5, 23.5}, {}}), std::invalid_argument);
}

TEST(GraspKlingbeilPlanner, SameSeedSameGraspsWhateverTheThreads) {
  const SyntheticFrame f = render(0.9, 25.0, SceneBox{{0, 0, 0.10}, {0.06, 0.16}}, std::nullopt);
  PlannerConfig one;
  one.threads = 1;
  PlannerConfig two = one;
  two.threads = 2;
  const auto a = plan_in_world(f, one), b = plan_in_world(f, two);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].score, b[i].score);
    EXPECT_EQ(a[i].position, b[i].position);
  }
}

TEST(GraspKlingbeilPlanner, ReportHasEveryStage) {
  const SyntheticFrame f = render(0.9, 25.0, SceneBox{{0, 0, 0.10}, {0.06, 0.16}}, std::nullopt);
  Planner planner(PlannerConfig{});
  planner.plan(f.view());
  const std::string json = planner.last_report_json();
  for (const char* stage : {"plane", "render_top_down", "prepare", "densify", "normals", "planar", "robust",
                            "collision", "camera_view", "top_down_view", "total", "support_plane", "all_colliding"})
    EXPECT_NE(json.find(std::string("\"") + stage + "\""), std::string::npos) << stage;
  EXPECT_GT(planner.last_report().times.total_ms, 0.0);
  EXPECT_EQ(planner.last_report().planar_per_angle.size(), 4u);
}

TEST(GraspKlingbeilConfig, KeysAreTheParameterNames) {
  const PlannerConfig c = config_from_json(R"({"max_spread": 0.07, "theta": [1, 2, 3], "seed": 7})");
  EXPECT_DOUBLE_EQ(c.max_spread, 0.07);
  EXPECT_DOUBLE_EQ(c.theta[1], 2.0);
  EXPECT_EQ(c.seed, 7u);
  const PlannerConfig back = config_from_json(config_to_json(c));
  EXPECT_DOUBLE_EQ(back.max_spread, 0.07);
  EXPECT_EQ(back.search_angles_deg, c.search_angles_deg);
}

TEST(GraspKlingbeilConfig, BadConfigNamesTheKey) {
  auto message = [](const char* json) {
    try {
      config_from_json(json);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(R"({"max_sprad": 1})"), "config: unknown key 'max_sprad'");
  EXPECT_EQ(message(R"({"top_n": "ten"})"), "config: 'top_n' must be an integer");
  EXPECT_EQ(message(R"({"downsample": 0})"), "config: 'downsample' must be in [1, 8]");
  EXPECT_NE(message("[1]").find("must be a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
