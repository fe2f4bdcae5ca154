// robot_sim's gripper signals against its own truth: for held, missed, two items,
// slipped and collision grasps the runner's inference (grasp_signals.h) on the
// signals agrees with what really happened. With CHECKOUT_RECORD_SIGNALS=<file>
// the signals are also written out as the fixture grasp_signals_test.cc judges.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "checkout/grasp_signals.h"
#include "scene.h"
#include "sim_robot.h"
#include "test_items.h"

namespace checkout::robot_sim {
namespace {

using runner::GraspSignalConfig;

checkout_gripper_signals to_abi(const GripperSignals& g) {
  checkout_gripper_signals s{};
  s.measured = CHECKOUT_SIGNAL_OPENING | CHECKOUT_SIGNAL_EFFORT | CHECKOUT_SIGNAL_PADS |
               CHECKOUT_SIGNAL_WRIST;
  s.opening_m = g.opening;
  s.opening_min_m = g.opening_min;
  s.effort_n = g.effort;
  s.effort_min_n = g.effort_min;
  for (int k = 0; k < 2; ++k) {
    s.pad_force_n[k] = g.pad[k];
    s.pad_force_min_n[k] = g.pad_min[k];
  }
  for (int k = 0; k < 3; ++k) s.wrist_force_n[k] = g.wrist[k];
  s.wrist_force_max_n = g.wrist_max;
  s.motion_fault = g.motion_fault;
  std::snprintf(s.motion_fault_message, sizeof s.motion_fault_message, "%s",
                g.motion_fault_message.c_str());
  return s;
}

const char* name(int32_t r) {
  switch (r) {
    case CHECKOUT_GRASP_HELD:
      return "held";
    case CHECKOUT_GRASP_MISSED:
      return "missed";
    case CHECKOUT_GRASP_SLIPPED:
      return "slipped";
    case CHECKOUT_GRASP_TWO_ITEMS:
      return "two_items";
    case CHECKOUT_GRASP_COLLISION:
      return "collision";
  }
  return "?";
}

// The two test boxes and a thin card; the kilo box slips below 9.8 N of grip.
std::string write_items() {
  return testing::write_test_items(R"(,
    {"name": "card", "shape": "box", "size_m": [0.05, 0.015, 0.03], "mass_kg": 0.05,
     "friction": 0.6, "color_rgb": [100, 200, 100], "gtin": "5012345678900", "symbology": "EAN-13",
     "label": {"face": "+x", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100})",
                                   "robot_sim_signal_items.json");
}

class SignalsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { items_ = new std::string(write_items()); }
  void SetUp() override {
    SimConfig c;
    c.items_path = *items_;
    c.depth_noise = c.color_noise = false;
    robot_ = std::make_unique<SimRobot>(c);
  }
  static void TearDownTestSuite() {
    if (const char* out = std::getenv("CHECKOUT_RECORD_SIGNALS"))
      std::ofstream(out) << recorded_.dump(1) << '\n';
  }

  void place(const std::vector<std::string>& names, const std::vector<Eigen::Vector3d>& xy) {
    SceneSpec s;
    s.items = names;
    robot_->reset_scene(s);
    World& w = robot_->world();
    for (int i = 0; i < w.num_items(); ++i)
      w.set_item_pose(i, make_pose({xy[i].x(), xy[i].y(), w.item(i).half[2] + 0.0005},
                                   Eigen::Quaterniond::Identity()));
    settle(w, 2.0);
  }

  static GraspCommand top_down(const Eigen::Vector3d& centre, double spread) {
    return testing::top_down_grasp(centre, spread);
  }

  // Executes `g` (and lifts when the truth says held), judges the signals, and
  // records them with the true outcomes. Returns {believed at close, believed after lift}.
  std::pair<std::string, std::string> run(const std::string& case_name, const GraspCommand& g) {
    const Outcome closed = robot_->execute_grasp(g);
    const checkout_gripper_signals at_close = to_abi(robot_->signals());
    const auto vc = runner::judge_closed(at_close, g.spread, cfg_);
    nlohmann::json rec{{"case", case_name},
                       {"spread_m", g.spread},
                       {"close", runner::signals_json(at_close)},
                       {"true_close", name(static_cast<int32_t>(closed.result))}};
    std::string lifted = "";
    if (closed.result == GraspResult::kHeld) {
      const Outcome l = robot_->lift();
      const checkout_gripper_signals after = to_abi(robot_->signals());
      rec["lift"] = runner::signals_json(after);
      rec["true_lift"] = name(static_cast<int32_t>(l.result));
      lifted = name(runner::judge_holding(after, at_close, cfg_).result);
      truth_lift_ = name(static_cast<int32_t>(l.result));
    }
    truth_close_ = name(static_cast<int32_t>(closed.result));
    recorded_.push_back(rec);
    return {name(vc.result), lifted};
  }

  static std::string* items_;
  static nlohmann::json recorded_;
  std::unique_ptr<SimRobot> robot_;
  GraspSignalConfig cfg_;
  std::string truth_close_, truth_lift_;
};

std::string* SignalsTest::items_ = nullptr;
nlohmann::json SignalsTest::recorded_ = nlohmann::json::array();

TEST_F(SignalsTest, HeldBoxIsJudgedHeldAtCloseAndAfterTheLift) {
  place({"small_box"}, {{0.6, 0.0, 0}});
  const auto [c, l] = run("held_small_box", top_down({0.6, 0.0, 0.03}, 0.05));
  EXPECT_EQ(truth_close_, "held");
  EXPECT_EQ(c, "held");
  EXPECT_EQ(truth_lift_, "held");
  EXPECT_EQ(l, "held");
  // The wrist carries the box's weight (0.1 kg): about -1 N along z.
  EXPECT_NEAR(robot_->signals().wrist.z(), -0.981, 0.3) << robot_->signals().wrist.transpose();
}

// ABI 1.4 set_grip_force: held at the force the runner computes from the weight,
// the fingers' effort in the next present is that force (the slip rule's
// reference), and the 100 g box stays in the hand; no more than the grasp's 40 N.
TEST_F(SignalsTest, ALiftedBoxHeldWithTheForceFromItsWeightStaysHeld) {
  place({"small_box"}, {{0.6, 0.0, 0}});
  const auto [c, l] = run("hold_small_box", top_down({0.6, 0.0, 0.03}, 0.05));
  ASSERT_EQ(l, "held");
  const checkout_gripper_signals lifted = to_abi(robot_->signals());
  GraspSignalConfig hold = cfg_;
  hold.hold_safety = 2;
  const double want = runner::hold_force_n(lifted, hold);
  EXPECT_GE(want, hold.hold_min_n);
  EXPECT_DOUBLE_EQ(robot_->hold_with(want), want);
  ColorImage img;
  EXPECT_EQ(robot_->present(M_PI / 2, CHECKOUT_PRESENT_UPRIGHT, &img).result, GraspResult::kHeld);
  const checkout_gripper_signals turned = to_abi(robot_->signals());
  EXPECT_NEAR(turned.effort_n, want, 0.5);
  EXPECT_NEAR(turned.effort_min_n, want, 0.5);
  EXPECT_EQ(robot_->held_item(), 0);
  EXPECT_DOUBLE_EQ(robot_->hold_with(100), 40);
  EXPECT_THROW(robot_->hold_with(0), std::exception);
}

TEST_F(SignalsTest, GraspBesideTheBoxIsJudgedMissed) {
  place({"small_box"}, {{0.6, 0.0, 0}});
  const auto [c, l] =
      run("missed_beside", top_down({0.6 + 0.015 + 0.02 + 0.0115, 0.0, 0.02}, 0.05));
  EXPECT_EQ(truth_close_, "missed");
  EXPECT_EQ(c, "missed");
}

TEST_F(SignalsTest, ACardCaughtBesideTheBoxIsTwoItemsFromTheOpeningOnlyWithAnExactPlan) {
  // The box is 50 mm along y; a 15 mm block stands 0.5 mm off its +y face. The
  // plan is for the box alone (spread 50 mm); the fingers open 20 mm wider and,
  // 7.75 mm off the box's centre, enclose both: they stop 7.8 mm past the plan.
  // The planner's spread error on one item reaches 17.5 mm on the work seeds
  // (grasp_signals.h), so the default threshold (14 mm) cannot see it; a plan
  // known to 6 mm could.
  cfg_.two_items_extra_m = 0.006;
  place({"small_box", "card"}, {{0.6, 0.0, 0}, {0.6, 0.025 + 0.008, 0}});
  const auto [c, l] = run("two_items_card", top_down({0.6, 0.00775, 0.02}, 0.05));
  EXPECT_EQ(truth_close_, "two_items");
  EXPECT_EQ(c, "two_items");  // the default's verdict on these signals: grasp_signals_test
}

TEST_F(SignalsTest, AKiloBoxInAWeakGripIsJudgedSlippedFromTheOpening) {
  place({"kilo_box"}, {{0.6, 0.0, 0}});
  robot_->set_grip_force(0.9 * 9.81);
  const auto [c, l] = run("slipped_kilo_box", top_down({0.6, 0.0, 0.05}, 0.06));
  EXPECT_EQ(truth_close_, "held");
  EXPECT_EQ(c, "held");
  EXPECT_EQ(truth_lift_, "slipped");
  EXPECT_EQ(l, "slipped");
}

TEST_F(SignalsTest, PadsLandingOnTheBoxTopIsACollision) {
  place({"kilo_box"}, {{0.6, 0.0, 0}});
  // Spread 10 mm: the fingers open to 30 mm, narrower than the 60 mm box.
  const auto [c, l] = run("collision_on_top", top_down({0.6, 0.0, 0.03}, 0.01));
  EXPECT_EQ(truth_close_, "collision");
  EXPECT_EQ(c, "collision");
}

}  // namespace
}  // namespace checkout::robot_sim
