// The runner's "table clear" check on frames robot_sim renders with its Kinect
// noise model: an empty table is clear, a 10 mm tile is not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "checkout/table_check.h"
#include "scene.h"
#include "sim_robot.h"

namespace checkout::robot_sim {
namespace {

checkout_depth_frame to_abi(const DepthImage& d) {
  checkout_depth_frame f{};
  f.width = d.k.width;
  f.height = d.k.height;
  f.xyz = d.xyz.data();
  f.intrinsics = {d.k.fx, d.k.fy, d.k.cx, d.k.cy};
  const Eigen::Quaterniond q(d.camera_pose.linear());
  for (int k = 0; k < 3; ++k) f.camera_pose.position[k] = d.camera_pose.translation()[k];
  f.camera_pose.orientation[0] = q.w();
  f.camera_pose.orientation[1] = q.x();
  f.camera_pose.orientation[2] = q.y();
  f.camera_pose.orientation[3] = q.z();
  return f;
}

class TableCheckRender : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto path = std::filesystem::temp_directory_path() / "robot_sim_tile_items.json";
    std::ofstream(path) << R"({"items": [
      {"name": "tile", "shape": "box", "size_m": [0.04, 0.04, 0.010], "mass_kg": 0.02,
       "friction": 0.6, "color_rgb": [180, 180, 180], "gtin": "4006381333931", "symbology": "EAN-13",
       "label": {"face": "+z", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100}]})";
    SimConfig c;
    c.items_path = path.string();
    c.depth_noise = true;  // the point of the test: noise must not look like an item
    robot_ = std::make_unique<SimRobot>(c);
    SceneSpec s;
    s.items = {"tile"};
    robot_->reset_scene(s);
    World& w = robot_->world();
    w.set_item_pose(0, make_pose({0.62, 0.05, 0.0055}, Eigen::Quaterniond::Identity()));
    settle(w, 0.5);
  }
  std::unique_ptr<SimRobot> robot_;
};

TEST_F(TableCheckRender, ATenMillimetreTileIsNotClear) {
  DepthImage img;
  robot_->capture(&img);
  const runner::TableCheck t = runner::check_table(to_abi(img), {});
  EXPECT_TRUE(t.pose_known);
  EXPECT_FALSE(t.clear);
  EXPECT_EQ(t.blobs, 1);
  EXPECT_GT(t.max_height_m, 0.008);
}

TEST_F(TableCheckRender, TheEmptyTableWithKinectNoiseIsClear) {
  robot_->world().park_item(0);
  for (int frame = 0; frame < 3; ++frame) {
    DepthImage img;
    robot_->capture(&img);
    const runner::TableCheck t = runner::check_table(to_abi(img), {});
    EXPECT_TRUE(t.clear) << "frame " << frame << ": " << t.blobs << " blobs, " << t.raised_px
                         << " px, top " << t.max_height_m;
  }
}

// An item that slips from the hand at the presentation point must come to rest
// where the head camera sees it, or the runner cannot tell it from an item gone
// (robot_sim work seeds, session 14: from (0.40, -0.40, 0.40) tubes and bottles
// rolled to y -0.38..-0.47 and the checkout asked a person). Dropped lying and
// standing, from the point itself.
TEST(PresentationPoint, AnItemDroppedThereComesToRestInTheHeadCamerasView) {
  SimConfig c;
  c.depth_noise = false;
  SimRobot robot(c);
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  for (const char* name : {"antiseptic_cream_tube", "soda_bottle", "tums", "duct_tape"}) {
    for (const auto& turn : {Eigen::Quaterniond::Identity(), lying}) {
      SceneSpec s;
      s.items = {name};
      robot.reset_scene(s);
      World& w = robot.world();
      w.set_item_pose(0, make_pose(layout::kPresentPoint, turn));
      settle(w, 3.0);
      ASSERT_TRUE(robot.truth().on_table.size() == 1u) << name << " left the table";
      DepthImage img;
      robot.capture(&img);
      const runner::TableCheck t = runner::check_table(to_abi(img), {});
      EXPECT_FALSE(t.clear) << name << " came to rest out of view at "
                            << w.item_pose(0).translation().transpose();
    }
  }
  // A slip comes with the hand's motion, and the items roll: the head camera sees
  // the table 12 cm around the point on every side (the old point lay 18 px inside
  // the image's edge).
  DepthImage img;
  robot.capture(&img);
  for (const auto& d : {Eigen::Vector2d(0.12, 0), Eigen::Vector2d(-0.12, 0),
                        Eigen::Vector2d(0, 0.12), Eigen::Vector2d(0, -0.12)}) {
    const Eigen::Vector3d on_table(layout::kPresentPoint.x() + d.x(),
                                   layout::kPresentPoint.y() + d.y(), 0);
    const Eigen::Vector3d c = img.camera_pose.inverse() * on_table;
    ASSERT_GT(c.z(), 0);
    const double u = img.k.fx * c.x() / c.z() + img.k.cx, v = img.k.fy * c.y() / c.z() + img.k.cy;
    EXPECT_TRUE(u >= 0 && u < img.k.width && v >= 0 && v < img.k.height)
        << on_table.transpose() << " is at pixel (" << u << ", " << v << ")";
  }
}

}  // namespace
}  // namespace checkout::robot_sim
