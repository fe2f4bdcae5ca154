// SimRobot::push (issue 11): the empty hand separates touching items.
#include <gtest/gtest.h>

#include <cmath>

#include "checkout/plugin_guard.h"
#include "scene.h"
#include "sim_robot.h"
#include "test_items.h"

namespace checkout::robot_sim {
namespace {

class SimRobotPushTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SimConfig c;
    c.items_path = testing::write_test_items("", "robot_sim_push_test_items.json");
    c.depth_noise = c.color_noise = false;
    robot_ = std::make_unique<SimRobot>(c);
  }

  void place(const std::vector<std::string>& names, const std::vector<Eigen::Vector3d>& xy,
             double yaw) {
    SceneSpec s;
    s.items = names;
    robot_->reset_scene(s);
    World& w = robot_->world();
    for (int i = 0; i < w.num_items(); ++i)
      w.set_item_pose(
          i, make_pose({xy[i].x(), xy[i].y(), w.item(i).half[2] + 0.0005},
                       Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))));
    settle(w, 2.0);
  }

  std::unique_ptr<SimRobot> robot_;
};

TEST_F(SimRobotPushTest, APushSeparatesTwoTouchingBoxes) {
  // Two small_boxes side by side along y (30 mm each), touching: 60 x 50 mm.
  place({"small_box", "small_box"}, {{0.6, -0.0151, 0}, {0.6, 0.0151, 0}}, M_PI / 2);
  const Eigen::Vector3d a0 = robot_->world().item_pose(0).translation();
  // The +y box's flank at x = 0.575, pushed 6 cm along +x.
  PushCommand push{{0.545, 0.0151, 0.02}, Eigen::Vector3d::UnitX(), 0.09};
  const Outcome o = robot_->push(push);
  EXPECT_EQ(o.message, "pushed");
  EXPECT_FALSE(robot_->signals().motion_fault) << robot_->signals().motion_fault_message;
  const Eigen::Vector3d a = robot_->world().item_pose(0).translation(),
                        b = robot_->world().item_pose(1).translation();
  EXPECT_GT(b.x() - a.x(), 0.04) << a.transpose() << " / " << b.transpose();
  EXPECT_LT((a - a0).norm(), 0.02) << "the other box stays";
  EXPECT_FALSE(robot_->world().parked(0) || robot_->world().parked(1));
}

TEST_F(SimRobotPushTest, APushIsRefusedWithAnItemInHandOrAMalformedDirection) {
  const Eigen::Vector3d at(0.6, 0.0, 0.02);
  place({"small_box"}, {at}, M_PI / 2);
  EXPECT_THROW(robot_->push({{0.5, 0, 0.02}, Eigen::Vector3d(1, 1, 0), 0.1}), sdk::InvalidInput);
  EXPECT_THROW(robot_->push({{0.5, 0, 0.02}, Eigen::Vector3d::UnitZ(), 0.1}), sdk::InvalidInput);
  EXPECT_THROW(robot_->push({{0.5, 0, 0.02}, Eigen::Vector3d::UnitX(), 0}), sdk::InvalidInput);
  ASSERT_EQ(robot_->execute_grasp(testing::top_down_grasp(at, 0.03, 0.02)).result,
            GraspResult::kHeld);
  ASSERT_EQ(robot_->lift().result, GraspResult::kHeld);
  EXPECT_THROW(robot_->push({{0.5, 0, 0.02}, Eigen::Vector3d::UnitX(), 0.1}), sdk::InvalidInput);
}

}  // namespace
}  // namespace checkout::robot_sim
