// The simulator's judge of a lift (true outcome for the experiment report) and the
// calibrated torsional friction it exposes: a lying bottle held at its middle
// stays level, held far off its middle it pivots between the pads.
#include "judge.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene.h"
#include "sim_robot.h"
#include "test_items.h"

namespace checkout::robot_sim {
namespace {

class JudgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SimConfig c;
    c.depth_noise = c.color_noise = false;
    robot_ = std::make_unique<SimRobot>(c);
  }

  // The soda bottle (66 mm, 0.62 kg) lying along base x at (0.6, 0), settled;
  // returns where its centre of mass lies (its body is heavier than the neck).
  Eigen::Vector3d lay_bottle() {
    SceneSpec s;
    s.items = {"soda_bottle"};
    robot_->reset_scene(s);
    World& w = robot_->world();
    w.set_item_pose(0, make_pose({0.6, 0.0, 0.0335}, Eigen::Quaterniond(Eigen::AngleAxisd(
                                                         M_PI / 2, Eigen::Vector3d::UnitY()))));
    settle(w, 1.0, true);
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (const ItemPart& p : w.item(0).parts)
      com += p.mass_kg * Eigen::Vector3d(p.pos[0], p.pos[1], p.pos[2]);
    return w.item_pose(0) * (com / w.item(0).mass_kg);
  }

  // Top-down grasp across the bottle (closing along base y) at x, then lift.
  LiftVerdict grasp_at(double x) {
    const GraspCommand g = testing::top_down_grasp({x, 0.0, 0.033}, 0.066, 0.03);
    const Outcome o = robot_->execute_grasp(g);
    EXPECT_EQ(o.result, GraspResult::kHeld) << o.message;
    robot_->lift();
    return last_verdict();
  }

  LiftVerdict last_verdict() {
    const auto j = nlohmann::json::parse(robot_->status_json())["truth"]["lift"];
    LiftVerdict v;
    v.outcome = j["outcome"];
    v.item = j["item"];
    v.rotation_deg = j["rotation_deg"];
    v.rise_m = j["rise_m"];
    v.hand_rise_m = j["hand_rise_m"];
    return v;
  }

  std::unique_ptr<SimRobot> robot_;
};

TEST_F(JudgeTest, BottleHeldAtItsMiddleRisesLevel) {
  const Eigen::Vector3d com = lay_bottle();
  const LiftVerdict v = grasp_at(com.x());
  EXPECT_EQ(v.outcome, "HELD") << v.to_json().dump();
  EXPECT_EQ(v.item, "soda_bottle");
  EXPECT_LT(v.rotation_deg, kMaxHeldRotationDeg);
  EXPECT_GT(v.rise_m, kMinRiseFraction * v.hand_rise_m);
}

TEST_F(JudgeTest, BottleHeldFarOffItsMiddlePivotsAndIsNotHeld) {
  // 70 mm off its centre of mass (pads still on the body): gravity's torque
  // 0.62 kg * g * 0.07 m = 0.43 N m against the pads' line contacts' 2 * 2.6 mm * 40 N = 0.21 N m.
  const Eigen::Vector3d com = lay_bottle();
  const LiftVerdict v = grasp_at(com.x() - 0.07);
  EXPECT_NE(v.outcome, "HELD") << v.to_json().dump();
  EXPECT_GT(v.rotation_deg, kMaxHeldRotationDeg) << v.to_json().dump();
}

TEST_F(JudgeTest, NothingRisingIsSlipped) {
  lay_bottle();
  const World& w = robot_->world();
  LiftSnapshot before = snapshot_for_judge(w);
  before.hand_z -= 0.2;  // as if the hand had risen 20 cm and left the bottle behind
  const LiftVerdict v = judge_lift(w, before);
  EXPECT_EQ(v.outcome, "SLIPPED");
  EXPECT_NEAR(v.hand_rise_m, 0.2, 1e-9);
}

}  // namespace
}  // namespace checkout::robot_sim
