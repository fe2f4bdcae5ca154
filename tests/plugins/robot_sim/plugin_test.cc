// The robot_sim plugin through its C ABI, loaded with dlopen like the host does.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "checkout/plugin.h"

namespace {

class PluginTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lib_ = dlopen(ROBOT_SIM_PLUGIN_PATH, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(lib_, nullptr) << dlerror();
    auto entry = reinterpret_cast<checkout_plugin_entry_fn>(dlsym(lib_, CHECKOUT_ENTRY_SYMBOL));
    ASSERT_NE(entry, nullptr);
    p_ = entry(CHECKOUT_ABI_MAJOR);
    ASSERT_NE(p_, nullptr);
    ASSERT_EQ(p_->kind, CHECKOUT_KIND_ROBOT_DRIVER);
    char err[256] = "";
    self_ = p_->create(R"({"noise_seed": 3})", err, sizeof(err));
    ASSERT_NE(self_, nullptr) << err;
  }
  void TearDown() override {
    if (self_) p_->destroy(self_);
  }
  void* lib_ = nullptr;
  const checkout_plugin* p_ = nullptr;
  void* self_ = nullptr;
};

TEST_F(PluginTest, BadConfigFailsCreateWithAReason) {
  char err[256] = "";
  EXPECT_EQ(p_->create(R"({"grip_force_n": -3})", err, sizeof(err)), nullptr);
  EXPECT_NE(std::string(err).find("grip_force_n"), std::string::npos) << err;
  EXPECT_EQ(p_->create(R"({"realtime": "yes"})", err, sizeof(err)), nullptr);
  EXPECT_NE(std::string(err).find("realtime"), std::string::npos) << err;
  void* paced = p_->create(R"({"realtime": false})", err, sizeof(err));
  EXPECT_NE(paced, nullptr) << err;
  if (paced) p_->destroy(paced);
}

TEST_F(PluginTest, ResetSceneRejectsUnknownScenarioAndItem) {
  const auto* ops = p_->robot_driver;
  EXPECT_EQ(ops->reset_scene(self_, R"({"scenario": "messy"})"), CHECKOUT_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(p_->last_error(self_)).find("scenario"), std::string::npos);
  EXPECT_EQ(ops->reset_scene(self_, R"({"items": ["unicorn"]})"), CHECKOUT_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(ops->reset_scene(self_, "not json"), CHECKOUT_ERR_INVALID_ARGUMENT);
}

TEST_F(PluginTest, CapturesAFrameOfTheSceneWithCameraPose) {
  const auto* ops = p_->robot_driver;
  ASSERT_EQ(ops->reset_scene(self_, R"({"scenario": "cluttered", "seed": 4})"), CHECKOUT_OK) << p_->last_error(self_);
  checkout_depth_frame f{};
  ASSERT_EQ(ops->capture_scene(self_, &f), CHECKOUT_OK) << p_->last_error(self_);
  EXPECT_EQ(f.width, 640u);
  EXPECT_EQ(f.intrinsics.fx, 525);
  // Camera sits above the table looking down and forward.
  EXPECT_GT(f.camera_pose.position[2], 0.3);
  int valid = 0;
  for (uint32_t i = 0; i < f.width * f.height; ++i) valid += !std::isnan(f.xyz[3 * i + 2]);
  EXPECT_GT(valid, 200000);
  // Through camera_pose the table (most of the frame) lies at base z = 0, items above.
  const Eigen::Quaterniond q(f.camera_pose.orientation[0], f.camera_pose.orientation[1],
                             f.camera_pose.orientation[2], f.camera_pose.orientation[3]);
  const Eigen::Vector3d t(f.camera_pose.position[0], f.camera_pose.position[1], f.camera_pose.position[2]);
  std::vector<double> z;
  for (uint32_t i = 0; i < f.width * f.height; ++i)
    if (!std::isnan(f.xyz[3 * i + 2]))
      z.push_back((q * Eigen::Vector3d(f.xyz[3 * i], f.xyz[3 * i + 1], f.xyz[3 * i + 2]) + t).z());
  std::sort(z.begin(), z.end());
  EXPECT_NEAR(z[z.size() / 2], 0.0, 0.004);
  EXPECT_GT(z[z.size() - 1 - z.size() / 200], 0.02);  // the items stand out
  int32_t empty = 1;
  ASSERT_EQ(ops->table_empty(self_, &empty), CHECKOUT_OK);
  EXPECT_EQ(empty, 0);
  const std::string status = ops->status_json(self_);
  EXPECT_NE(status.find("\"fault\":null"), std::string::npos) << status;
  EXPECT_NE(status.find("gtin"), std::string::npos) << status;
}

TEST_F(PluginTest, DropWithEmptyHandIsAFault) {
  EXPECT_EQ(p_->robot_driver->drop_in_bag(self_), CHECKOUT_ERR_FAULT);
  EXPECT_NE(std::string(p_->last_error(self_)).find("holds nothing"), std::string::npos);
}

TEST_F(PluginTest, NonUnitQuaternionIsInvalid) {
  checkout_grasp g{};
  g.pose.orientation[0] = 2;
  checkout_grasp_outcome o{};
  EXPECT_EQ(p_->robot_driver->execute_grasp(self_, &g, &o), CHECKOUT_ERR_INVALID_ARGUMENT);
}

TEST_F(PluginTest, ReportsGripperSignalsAsAnAbi11Driver) {
  EXPECT_GE(p_->abi_minor, 1u);
  ASSERT_NE(p_->robot_driver->gripper_signals, nullptr);
  ASSERT_EQ(p_->robot_driver->reset_scene(self_, R"({"scenario": "single", "seed": 2})"),
            CHECKOUT_OK);
  checkout_gripper_signals s{};
  ASSERT_EQ(p_->robot_driver->gripper_signals(self_, &s), CHECKOUT_OK);
  EXPECT_EQ(s.measured, CHECKOUT_SIGNAL_OPENING | CHECKOUT_SIGNAL_EFFORT | CHECKOUT_SIGNAL_PADS |
                            CHECKOUT_SIGNAL_WRIST);
  // Fresh scene, open hand holding nothing.
  EXPECT_GT(s.opening_m, 0.05);
  EXPECT_LT(s.pad_force_n[0] + s.pad_force_n[1], 0.3);
}

TEST_F(PluginTest, HideTruthLeavesVerdictsToTheHostAndNamesNoItems) {
  char err[256] = "";
  void* hidden = p_->create(R"({"noise_seed": 3, "hide_truth": true})", err, sizeof(err));
  ASSERT_NE(hidden, nullptr) << err;
  const auto* ops = p_->robot_driver;
  ASSERT_EQ(ops->reset_scene(hidden, R"({"scenario": "single", "seed": 2})"), CHECKOUT_OK);
  checkout_grasp g{};
  g.pose.position[0] = 0.6;
  g.pose.position[2] = 0.2;  // in the air above the table: closes on nothing
  // Gripper frame x = -z (approach down), y = +y: a quarter turn about +y.
  g.pose.orientation[0] = std::sqrt(0.5);
  g.pose.orientation[2] = std::sqrt(0.5);
  g.spread = 0.03;
  checkout_grasp_outcome o{};
  ASSERT_EQ(ops->execute_grasp(hidden, &g, &o), CHECKOUT_OK) << p_->last_error(hidden);
  EXPECT_EQ(o.result, CHECKOUT_GRASP_UNJUDGED);
  EXPECT_STREQ(o.message, "");
  checkout_gripper_signals s{};
  ASSERT_EQ(ops->gripper_signals(hidden, &s), CHECKOUT_OK);
  EXPECT_LT(s.opening_m, 0.004);  // the fingers reached the closed stop
  int32_t empty = 0;
  EXPECT_EQ(ops->table_empty(hidden, &empty), CHECKOUT_ERR_UNSUPPORTED);
  const std::string status = ops->status_json(hidden);
  EXPECT_EQ(status.find("on_table"), std::string::npos) << status;
  EXPECT_EQ(status.find("gtin"), std::string::npos) << status;
  p_->destroy(hidden);
}

}  // namespace
