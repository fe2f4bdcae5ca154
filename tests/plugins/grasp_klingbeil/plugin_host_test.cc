// The built plugin, loaded through the server's plugin host (dlopen), plans on a
// frame handed to it through the C ABI.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "plugin_host/plugin_host.h"
#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

using host::GraspPlanner;
using host::PluginError;
using host::PluginHost;

checkout_depth_frame c_frame(const testing::SyntheticFrame& f, const Eigen::Isometry3d& pose) {
  checkout_depth_frame d{};
  d.width = static_cast<uint32_t>(f.width);
  d.height = static_cast<uint32_t>(f.height);
  d.xyz = f.xyz.data();
  d.intrinsics = {f.intrinsics.fx, f.intrinsics.fy, f.intrinsics.cx, f.intrinsics.cy};
  const Eigen::Quaterniond q(pose.linear());
  d.camera_pose = {{pose.translation().x(), pose.translation().y(), pose.translation().z()},
                   {q.w(), q.x(), q.y(), q.z()}};
  return d;
}

TEST(GraspKlingbeilPlugin, LoadsThroughTheHostAndPlans) {
  PluginHost plugins({CHECKOUT_PLUGIN_DIR});
  auto lib = plugins.load("grasp_klingbeil", CHECKOUT_KIND_GRASP_PLANNER);
  EXPECT_EQ(lib->name(), "grasp_klingbeil");
  GraspPlanner planner(lib, R"({"top_n": 5, "seed": 3})");
  const testing::SyntheticFrame f = testing::render(0.9, 25.0, testing::SceneBox{{0, 0, 0.10}, {0.06, 0.16}},
                                                    std::nullopt);
  const std::vector<checkout_grasp> grasps = planner.plan(c_frame(f, f.world_from_camera), 16);
  ASSERT_FALSE(grasps.empty());
  EXPECT_LE(grasps.size(), 5u);
  const checkout_grasp& g = grasps.front();
  // Base frame = world: the box's narrow side is along x, the approach points down.
  EXPECT_GT(std::abs(g.closing[0]), 0.95);
  EXPECT_LT(g.approach[2], -0.8);
  EXPECT_NEAR(g.spread, 0.06, 0.012);
  EXPECT_EQ(g.collision_free, 1);
  EXPECT_EQ(f.label_at(g.contact_px[0][0], g.contact_px[0][1]), 1);
  EXPECT_EQ(f.label_at(g.contact_px[1][0], g.contact_px[1][1]), 1);
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(g.pose.position[a], 0.5 * (g.contact[0][a] + g.contact[1][a]), 1e-9);
  EXPECT_GT(g.score, 0.0);
  EXPECT_GT(g.grasp_depth, 0.0);
  EXPECT_NE(planner.last_report().find("\"normals\""), std::string::npos);
}

TEST(GraspKlingbeilPlugin, BadInputIsAnErrorNotACrash) {
  PluginHost plugins({CHECKOUT_PLUGIN_DIR});
  auto lib = plugins.load("grasp_klingbeil", CHECKOUT_KIND_GRASP_PLANNER);
  EXPECT_THROW(GraspPlanner(lib, R"({"no_such_key": 1})"), PluginError);
  GraspPlanner planner(lib, "{}");
  std::vector<float> nan(3 * 64 * 48, std::numeric_limits<float>::quiet_NaN());
  checkout_depth_frame d{};
  d.width = 64;
  d.height = 48;
  d.xyz = nan.data();
  d.intrinsics = {525, 525, 31.5, 23.5};
  d.camera_pose.orientation[0] = 1;
  try {
    planner.plan(d);
    FAIL() << "no error";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("no valid depth"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
