// The planner on analytic frames with known answers.
#include "planner.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>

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
  const SyntheticFrame f =
      render(0.9, tilt_deg, SceneBox{{0, 0, 0.10}, {0.06, 0.16}}, std::nullopt);
  const std::vector<Grasp> grasps = plan_in_world(f);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_TRUE(on_object(f, g)) << "contacts " << g.contact[0].transpose() << " / "
                               << g.contact[1].transpose() << " at px " << g.contact_px[0][0] << ","
                               << g.contact_px[0][1] << " / " << g.contact_px[1][0] << ","
                               << g.contact_px[1][1];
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
    EXPECT_TRUE(g.collision_free) << "points in finger, finger, palm: " << g.points_in_boxes[0]
                                  << " " << g.points_in_boxes[1] << " " << g.points_in_boxes[2];
  }
  EXPECT_NEAR((g.pregrasp - g.position).norm(), PlannerConfig{}.pregrasp_distance, 1e-9);
  EXPECT_NEAR(g.approach.dot(g.closing), 0.0, 1e-9);
  EXPECT_NEAR(g.orientation.norm(), 1.0, 1e-9);
}

TEST(GraspKlingbeilPlanner, BoxFromAboveClosesAcrossNarrowSide) { expect_narrow_side_grasp(0.0); }
TEST(GraspKlingbeilPlanner, BoxFromObliqueCameraClosesAcrossNarrowSide) {
  expect_narrow_side_grasp(30.0);
}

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
  off.support_plane = "off";  // as the file's plan below: only the tilt preference differs
  const std::vector<Grasp> unconstrained = plan_in_world(f, off);
  ASSERT_FALSE(unconstrained.empty());
  EXPECT_GT(std::abs(unconstrained.front().closing.z()), max_sin)
      << "without the preference the best grasp should close in the camera's vertical plane; "
         "closing "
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

// Kinect v1 depth, seeded: axial noise sigma_z = 0.0012 + 0.0019 (z - 0.4)^2
// (Nguyen et al. 2012) and 1/8 px disparity steps (facts.md); each point moves
// along its ray.
void add_axial_noise(SyntheticFrame* f, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (size_t i = 0; i < f->xyz.size(); i += 3) {
    const double z = f->xyz[i + 2];
    if (std::isnan(z)) continue;
    const double noisy = z + (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4)) * g(rng);
    // Disparity quantised to 1/8 px (f = 525 px, b = 7.5 cm), as a Kinect's.
    const double fb = 525 * 0.075;
    const double scale = fb / (std::round(8 * fb / noisy) / 8) / z;
    for (int a = 0; a < 3; ++a) f->xyz[i + a] = static_cast<float>(f->xyz[i + a] * scale);
  }
}

struct FlatCase {
  double distance, height;
  bool strict;  ///< also collision-free, and not so without the table
};

class FlatItemWithPose : public ::testing::TestWithParam<FlatCase> {};

// A blister carton (96 x 50 mm) 10-16 mm thick lying flat, at the simulated head
// camera's range (0.62 m up, 47 deg below the horizon; items 0.7-1.1 m away),
// noisy, with the camera pose known. Its top steps 12 mm in depth from the
// table, under edge_jump_per_m * z (17-22 mm): only the table found in the frame
// makes its outline an edge. The best grasp must come from above and close
// across the 50 mm width on the carton; for the 10-12 mm ones it is also
// collision-free, which without the table it is not. (The 16 mm carton 1.0 m
// away: its best grasp's finger box holds a few of the table's noisy points.)
TEST_P(FlatItemWithPose, IsGraspedAcrossItsWidthFromAbove) {
  const FlatCase tc = GetParam();
  const double tilt = 43.0;
  SyntheticFrame f = render(tc.distance * std::cos(tilt * std::numbers::pi / 180.0), tilt,
                            SceneBox{{0, 0, tc.height}, {0.096, 0.050}}, std::nullopt);
  add_axial_noise(&f, 11);
  Planner planner{PlannerConfig{}};
  DepthFrameView view = f.view();
  view.camera_pose = f.world_from_camera;
  const std::vector<Grasp> grasps = planner.plan(view);
  const PlanReport& rep = planner.last_report();
  EXPECT_TRUE(rep.plane_for_edges) << rep.support.note;
  EXPECT_FALSE(rep.plane_estimated);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_EQ(g.view, GraspView::kTopDown);
  EXPECT_LT(g.approach.z(), -0.99) << "approach " << g.approach.transpose();
  EXPECT_GT(std::abs(g.closing.y()), 0.95) << "closing " << g.closing.transpose();
  EXPECT_NEAR(g.spread, 0.050, 0.015);
  EXPECT_LT(std::abs(g.position.x()), 0.048);
  EXPECT_LT(std::abs(g.position.y()), 0.025);
  EXPECT_GT(g.position.z(), 0.0);
  EXPECT_LT(g.position.z(), tc.height);

  if (!tc.strict) return;
  EXPECT_TRUE(g.collision_free) << "points in finger, finger, palm: " << g.points_in_boxes[0] << " "
                                << g.points_in_boxes[1] << " " << g.points_in_boxes[2];
  // Without the table (edges by depth jumps only) the best grasp is no
  // collision-free top-down grasp across the carton: its fingers, set by a
  // blurred outline, reach into the table's points. (The edge rule alone: turned
  // square and slid onto its middle, the 1.1 m carton's grasp is free without
  // the table too.)
  PlannerConfig no_table;
  no_table.support_plane = "off";
  no_table.align_closing = false;
  no_table.slide_to_weight = false;
  Planner without{no_table};
  const std::vector<Grasp> w = without.plan(view);
  if (w.empty()) return;
  const Grasp& h = w.front();
  EXPECT_FALSE(h.collision_free && h.view == GraspView::kTopDown && std::abs(h.closing.y()) > 0.95)
      << "without the table: a free top-down grasp at " << h.position.transpose();
}

INSTANTIATE_TEST_SUITE_P(Cartons, FlatItemWithPose,
                         ::testing::Values(FlatCase{0.85, 0.012, true}, FlatCase{1.1, 0.012, true},
                                           FlatCase{0.7, 0.010, true},
                                           FlatCase{1.0, 0.016, false}));

// A table tilted out of the base frame's xy plane is not the table the pose
// says: it is not used for edges.
TEST(GraspKlingbeilPlanner, APlaneNotLevelInTheBaseFrameIsNotUsedForEdges) {
  const SyntheticFrame f =
      render(0.62, 43.0, SceneBox{{0, 0, 0.012}, {0.096, 0.050}}, std::nullopt);
  Planner planner{PlannerConfig{}};
  DepthFrameView view = f.view();
  view.camera_pose =
      f.world_from_camera * Eigen::Isometry3d(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  planner.plan(view);
  EXPECT_FALSE(planner.last_report().plane_for_edges);
  EXPECT_NE(planner.last_report().support.note.find("not level"), std::string::npos)
      << planner.last_report().support.note;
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

// Whether a top-down grasp's finger boxes (planner_config.h's hand model: each
// finger finger_clearance outside its contact, finger_thickness thick, pad_width
// wide, from tip_overshoot below the contacts up) reach into a standing cylinder.
bool finger_meets_cylinder(const Grasp& g, const SceneCylinder& cyl, const PlannerConfig& c) {
  const Eigen::Vector3d pad = g.approach.cross(g.closing).normalized();
  const double tip_z = g.position.z() - c.tip_overshoot;
  if (tip_z > cyl.height) return false;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    for (double across = 0; across <= c.finger_thickness + 1e-9; across += 0.001)
      for (double w = -0.5 * c.pad_width; w <= 0.5 * c.pad_width + 1e-9; w += 0.001) {
        const Eigen::Vector3d p =
            g.position + sign * (0.5 * g.spread + c.finger_clearance + across) * g.closing +
            w * pad;
        if (std::hypot(p.x() - cyl.axis_xy.x(), p.y() - cyl.axis_xy.y()) < cyl.radius) return true;
      }
  }
  return false;
}

// Clutter: a 26 mm cylinder 15 cm tall stands 2 mm behind an 18 cm box, wholly
// in the box's shadow from the oblique head camera (its top 7 mm under the
// grazing ray), taller than the fingertips reach down the box (14.3 cm). By J_G
// the box is closed across its 5 cm side, toward the camera, and the far finger
// comes down where the camera saw nothing: on the hidden cylinder. Clear of the
// unseen space, the first grasp closes across the 7 cm side beside the box's
// seen flanks, and its fingers miss the cylinder.
TEST(GraspKlingbeilPlanner, AGraspClearOfTheUnseenSpaceRanksFirst) {
  const SceneCylinder hidden{{0.0, 0.04}, 0.013, 0.15};
  const SyntheticFrame f = render(0.9, 43.0, SceneBox{{0, 0, 0.18}, {0.07, 0.05}}, hidden);
  PlannerConfig c;
  c.approach_view = "top_down";
  const std::vector<Grasp> grasps = plan_in_world(f, c);
  ASSERT_FALSE(grasps.empty());
  const Grasp& g = grasps.front();
  EXPECT_TRUE(g.collision_free);
  EXPECT_TRUE(g.clear_of_unseen) << "points in the unseen space: " << g.points_in_unseen[0] << " "
                                 << g.points_in_unseen[1] << " " << g.points_in_unseen[2];
  EXPECT_GT(std::abs(g.closing.x()), 0.95) << "closing " << g.closing.transpose();
  EXPECT_FALSE(finger_meets_cylinder(g, hidden, c));
  // The contrast, J_G order among the collision-free grasps (the planner before).
  c.rank_clear_of_unseen = false;
  const std::vector<Grasp> by_score = plan_in_world(f, c);
  ASSERT_FALSE(by_score.empty());
  EXPECT_TRUE(by_score.front().collision_free);
  EXPECT_FALSE(by_score.front().clear_of_unseen);
  EXPECT_TRUE(finger_meets_cylinder(by_score.front(), hidden, c))
      << "closing " << by_score.front().closing.transpose() << " at "
      << by_score.front().position.transpose() << " spread " << by_score.front().spread;
}

// From above, a lone item is planned with lone_item_search_angles_deg and its
// grasps may be squared and slid; an item with a neighbour within
// move_clearance keeps the paper's grasps (a moved finger may go down on the
// neighbour), one with a neighbour farther away may be moved.
TEST(GraspKlingbeilPlanner, GraspsAreMovedOnlyOnAnItemClearOfOthers) {
  const SceneBox box{{0, 0, 0.10}, {0.07, 0.05}};
  auto report_of = [&](const std::optional<SceneCylinder>& cyl) {
    const SyntheticFrame f = render(0.9, 43.0, box, cyl);
    Planner planner(PlannerConfig{});
    DepthFrameView view = f.view();
    view.camera_pose = f.world_from_camera;
    planner.plan(view);
    return planner.last_report();
  };
  const PlanReport alone = report_of(std::nullopt);
  EXPECT_TRUE(alone.lone_item);
  EXPECT_EQ(alone.planar_per_angle.size(), 8u);
  EXPECT_EQ(alone.moves_near_others, 0);
  const PlanReport near = report_of(SceneCylinder{{0.065, 0.0}, 0.015, 0.08});  // 1.5 cm gap
  EXPECT_FALSE(near.lone_item);
  EXPECT_EQ(near.planar_per_angle.size(), 4u);
  EXPECT_GT(near.moves_near_others, 0);
  EXPECT_EQ(near.squared_or_slid, 0);
  const PlanReport far = report_of(SceneCylinder{{0.20, 0.0}, 0.015, 0.08});
  EXPECT_FALSE(far.lone_item);
  EXPECT_EQ(far.moves_near_others, 0);
}

TEST(GraspKlingbeilPlanner, ObjectWiderThanMaxSpreadGetsNoGrasp) {
  const SyntheticFrame f = render(0.9, 20.0, SceneBox{{0, 0, 0.08}, {0.12, 0.20}}, std::nullopt);
  for (const Grasp& g : plan_in_world(f)) {
    EXPECT_FALSE(f.label_at(g.contact_px[0][0], g.contact_px[0][1]) == 1 ||
                 f.label_at(g.contact_px[1][0], g.contact_px[1][1]) == 1)
        << "grasp on the wide box, spread " << g.spread << " px " << g.contact_px[0][0] << ","
        << g.contact_px[0][1] << " " << g.contact_px[1][0] << "," << g.contact_px[1][1] << " angle "
        << g.search_angle_deg << " depth " << g.grasp_depth << " contacts "
        << g.contact[0].transpose() << " | " << g.contact[1].transpose();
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
  EXPECT_THROW(planner.plan({0, 48, xyz.data(), {525, 525, 31.5, 23.5}, {}}),
               std::invalid_argument);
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
  for (const char* stage : {"plane", "render_top_down", "prepare", "densify", "normals", "planar",
                            "robust", "collision", "camera_view", "top_down_view", "total",
                            "support_plane", "all_colliding", "lone_item", "moves_near_others"})
    EXPECT_NE(json.find(std::string("\"") + stage + "\""), std::string::npos) << stage;
  EXPECT_GT(planner.last_report().times.total_ms, 0.0);
  // The camera view's 4 angles, summed by index with the top-down view's 8 (a
  // lone item: lone_item_search_angles_deg).
  EXPECT_TRUE(planner.last_report().lone_item);
  EXPECT_EQ(planner.last_report().planar_per_angle.size(), 8u);
}

TEST(GraspKlingbeilConfig, KeysAreTheParameterNames) {
  const PlannerConfig c =
      config_from_json(R"({"max_spread": 0.07, "theta": [1, 2, 3], "seed": 7})");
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
