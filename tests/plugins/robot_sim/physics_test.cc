// Physics credibility checks of the simulated cell: Coulomb friction at the grip,
// two-item and missed grasps, no creep at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "checkout/plugin.h"
#include "label_truth.h"
#include "scene.h"
#include "sim_robot.h"
#include "test_items.h"

namespace checkout::robot_sim {
namespace {

class PhysicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SimConfig c;
    c.items_path = testing::write_test_items();
    c.depth_noise = c.color_noise = false;
    robot_ = std::make_unique<SimRobot>(c);
  }

  /// Scene with the named items, each put at `xy`, turned by `yaw` about z, and settled.
  void place(const std::vector<std::string>& names, const std::vector<Eigen::Vector3d>& xy, double yaw = 0) {
    SceneSpec s;
    s.items = names;
    robot_->reset_scene(s);
    World& w = robot_->world();
    for (int i = 0; i < w.num_items(); ++i) {
      const double h = w.item(i).half[2];
      w.set_item_pose(i, make_pose({xy[i].x(), xy[i].y(), h + 0.0005},
                                   Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))));
    }
    settle(w, 2.0);
  }

  static GraspCommand top_down(const Eigen::Vector3d& centre, double spread, double depth) {
    return testing::top_down_grasp(centre, spread, depth);
  }

  GraspResult grasp_and_lift(const GraspCommand& g) {
    Outcome o = robot_->execute_grasp(g);
    if (o.result == GraspResult::kHeld) o = robot_->lift();
    last_ = o.message;
    return o.result;
  }

  std::string last_;

  std::unique_ptr<SimRobot> robot_;
  void hold_one_and_move_the_other(const Eigen::Vector3d& to, int* held, int* other);
};

// A 1 kg box with mu 0.5 needs m g / (2 mu) = 9.81 N per finger to hang on friction.
TEST_F(PhysicsTest, CoulombThresholdWithinTenPercent) {
  const double threshold = 1.0 * 9.81 / (2 * 0.5);
  const Eigen::Vector3d at(0.6, 0.0, 0.03);
  place({"kilo_box"}, {at});
  robot_->set_grip_force(1.1 * threshold);
  EXPECT_EQ(grasp_and_lift(top_down(at, 0.06, 0.03)), GraspResult::kHeld) << robot_->status_json();
  place({"kilo_box"}, {at});
  robot_->set_grip_force(0.9 * threshold);
  EXPECT_EQ(grasp_and_lift(top_down(at, 0.06, 0.03)), GraspResult::kSlipped) << robot_->status_json();
}

// The truth names where each item on the table lies (an item that rolled out of
// the head camera's view is still on the table).
TEST_F(PhysicsTest, TheTruthSaysWhereAnItemOnTheTableLies) {
  const Eigen::Vector3d at(0.6, -0.05, 0.03);
  place({"kilo_box"}, {at});
  const auto on_table = nlohmann::json::parse(robot_->status_json())["on_table"];
  ASSERT_EQ(on_table.size(), 1u);
  const auto pos = on_table[0]["pos_m"].get<std::vector<double>>();
  ASSERT_EQ(pos.size(), 3u);
  EXPECT_NEAR(pos[0], 0.6, 0.002);
  EXPECT_NEAR(pos[1], -0.05, 0.002);
}

TEST_F(PhysicsTest, SpanningTwoTouchingBoxesReportsTwoItems) {
  // small_box turned 90 deg is 30 mm along y: two side by side make a 60 mm block.
  place({"small_box", "small_box"}, {{0.6, -0.0151, 0}, {0.6, 0.0151, 0}}, M_PI / 2);
  const GraspResult r = grasp_and_lift(top_down({0.6, 0.0, 0.02}, 0.06, 0.02));
  EXPECT_EQ(r, GraspResult::kTwoItems) << last_;
}

TEST_F(PhysicsTest, GraspTwoCentimetresBesideIsMissed) {
  place({"small_box"}, {{0.6, 0.0, 0}}, M_PI / 2);
  // Turned, the box spans x in [0.575, 0.625]; the pads (23 mm wide along x) end 2 cm
  // beyond its face.
  const Outcome o = robot_->execute_grasp(top_down({0.625 + 0.02 + 0.0115, 0.0, 0.02}, 0.03, 0.02));
  EXPECT_EQ(o.result, GraspResult::kMissed) << o.message;
}

TEST_F(PhysicsTest, RestingItemDoesNotCreep) {
  place({"kilo_box", "small_box"}, {{0.6, 0.0, 0}, {0.5, 0.1, 0}});
  World& w = robot_->world();
  const Eigen::Isometry3d a0 = w.item_pose(0), b0 = w.item_pose(1);
  w.step(2500);  // 5 s
  EXPECT_LT((w.item_pose(0).translation() - a0.translation()).norm(), 5e-4);
  EXPECT_LT((w.item_pose(1).translation() - b0.translation()).norm(), 5e-4);
  EXPECT_LT(Eigen::Quaterniond(w.item_pose(0).linear()).angularDistance(Eigen::Quaterniond(a0.linear())), 0.01);
}

TEST_F(PhysicsTest, HeldItemSurvivesPresentAndGoesToBag) {
  const Eigen::Vector3d at(0.6, 0.0, 0.02);
  place({"small_box"}, {at}, M_PI / 2);
  robot_->set_grip_force(40);
  ASSERT_EQ(grasp_and_lift(top_down(at, 0.03, 0.02)), GraspResult::kHeld) << last_;
  ColorImage img;
  for (double a : {0.0, 0.52, 1.05, 3.14}) EXPECT_EQ(robot_->present(a, false, &img).result, GraspResult::kHeld);
  EXPECT_EQ(robot_->present(0.0, true, &img).result, GraspResult::kHeld);
  EXPECT_EQ(img.width, 1600);
  EXPECT_FALSE(robot_->table_empty() && robot_->held_item() < 0);
  robot_->drop_in_bag();
  EXPECT_TRUE(robot_->table_empty());
  EXPECT_NE(robot_->status_json().find("\"bagged\":1"), std::string::npos) << robot_->status_json();
}

// The small box grasped and lifted from (0.6, 0), the kilo box moved to `to`.
void PhysicsTest::hold_one_and_move_the_other(const Eigen::Vector3d& to, int* held, int* other) {
  const Eigen::Vector3d at(0.6, 0.0, 0.02);
  place({"small_box", "kilo_box"}, {at, Eigen::Vector3d(0.6, 0.3, 0.03)});
  ASSERT_EQ(grasp_and_lift(top_down(at, 0.03, 0.02)), GraspResult::kHeld) << last_;
  *held = robot_->held_item();
  *other = 1 - *held;
  robot_->world().set_item_pose(*other, make_pose(to, Eigen::Quaterniond::Identity()));
}

// The experiments' truth of what left the table: once, against the operation it
// left in, as the held item or another; a bagged item is not gone.
TEST_F(PhysicsTest, AnItemOffTheTableIsLoggedOnceAgainstItsOperation) {
  int held = -1, other = -1;
  ASSERT_NO_FATAL_FAILURE(hold_one_and_move_the_other({1.3, 0.3, 0.03}, &held, &other));
  World& w = robot_->world();
  settle(w, 0.5);
  robot_->note_gone("present", held);
  robot_->note_gone("place_back", held);
  robot_->drop_in_bag();
  robot_->note_gone("drop_in_bag", held);
  const auto gone = nlohmann::json::parse(robot_->status_json())["gone"];
  ASSERT_EQ(gone.size(), 1u) << gone;
  EXPECT_EQ(gone[0]["op"], "present");
  EXPECT_EQ(gone[0]["item"], w.item(other).name);
  EXPECT_FALSE(gone[0]["held"].get<bool>());
}

// An item past the table's edge at the end of an operation left in it, though no
// settle has parked it yet (a bottle still rolling when present's settle ended
// was logged in a later place_back).
TEST_F(PhysicsTest, AnItemPastTheEdgeIsLoggedInTheOperationItLeftInBeforeItIsParked) {
  int held = -1, other = -1;
  ASSERT_NO_FATAL_FAILURE(hold_one_and_move_the_other({0.6, 0.60, 0.03}, &held, &other));
  World& w = robot_->world();
  ASSERT_FALSE(w.parked(other));
  robot_->end_motion("present", held);
  settle(w, 0.5);
  robot_->end_motion("place_back", held);
  const auto gone = nlohmann::json::parse(robot_->status_json())["gone"];
  ASSERT_EQ(gone.size(), 1u) << gone;
  EXPECT_EQ(gone[0]["op"], "present");
  EXPECT_FALSE(gone[0]["held"].get<bool>());
}

// The table's collider goes on past its edges; the table does not: an item there
// falls off it when the operation ends, and the hand's item stays in the hand.
TEST_F(PhysicsTest, AnItemPastTheEdgeFallsOffWhenTheOperationEnds) {
  int held = -1, other = -1;
  ASSERT_NO_FATAL_FAILURE(hold_one_and_move_the_other({1.10, 0.3, 0.03}, &held, &other));
  World& w = robot_->world();
  robot_->end_motion("present", held);
  EXPECT_TRUE(w.parked(other));
  EXPECT_FALSE(w.parked(held));
  EXPECT_EQ(robot_->held_item(), held);
  EXPECT_TRUE(robot_->table_empty()) << "the held item is not on the table, the other fell";
}

TEST_F(PhysicsTest, PlaceBackLandsOnAnotherFace) {
  const Eigen::Vector3d at(0.6, 0.0, 0.02);
  place({"small_box"}, {at}, M_PI / 2);
  ASSERT_EQ(grasp_and_lift(top_down(at, 0.03, 0.02)), GraspResult::kHeld) << last_;
  const Outcome o = robot_->place_back();
  EXPECT_EQ(o.result, GraspResult::kHeld) << o.message;
  // Item z axis pointed up before; after a quarter turn it lies on another face.
  const Eigen::Vector3d up = robot_->world().item_pose(0).linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::abs(up.z()), 0.5) << up.transpose();
  EXPECT_FALSE(robot_->table_empty());
}

// A noiseless robot's scene of the main catalogue's `name` alone, lying at (0.6, 0)
// turned by `q` (its first half extent, a cylinder's radius, above the table),
// settled. Returns that half extent.
double lay_down(SimRobot& robot, const std::string& name, const Eigen::Quaterniond& q) {
  SceneSpec s;
  s.items = {name};
  robot.reset_scene(s);
  World& w = robot.world();
  const double r = w.item(0).half[0];
  w.set_item_pose(0, make_pose({0.6, 0.0, r + 0.0005}, q));
  settle(w, 2.0);
  return r;
}

SimConfig noiseless_main_catalogue() {
  SimConfig c;
  c.items_path = Catalogue::default_path();
  c.depth_noise = c.color_noise = false;
  return c;
}

// The antiseptic tube lying with its axis along x and its label (the body's local
// +x) toward +y, grasped from above across its middle and lifted: what the grasp
// or, when it held, the lift reported.
GraspResult lift_tube_held_across(SimRobot& robot) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  lay_down(robot, "antiseptic_cream_tube", q);
  const double top = robot.world().item_pose(0).translation().z() + 0.014;
  const Outcome o =
      robot.execute_grasp(testing::top_down_grasp({0.6, 0.0, top - 0.02}, 0.028, 0.02));
  return o.result == GraspResult::kHeld ? robot.lift().result : o.result;
}

// Issue 11: the duct tape roll (main catalogue) lying on its side, pinched by
// its flat faces from above, presented and dropped in the bag. On the way one
// 2 ms step of MuJoCo's solver has both pad contacts at 0 N while the roll stays
// pinched; drop_in_bag took that for a lost grip, carried the roll home and it
// was lost (work seed 2, single checkout #6, read and then not bagged). A grip
// is lost only when a pad stays without force for 10 ms.
TEST(PhysicsCatalogueTest, DuctTapeHeldByItsFlatFacesGoesIntoTheBag) {
  SimRobot robot(noiseless_main_catalogue());
  const double r =
      lay_down(robot, "duct_tape", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
  Outcome o = robot.execute_grasp(testing::top_down_grasp({0.6, 0.0, 2 * r - 0.032}, 0.048, 0.032));
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  o = robot.lift();
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  ColorImage img;
  ASSERT_EQ(robot.present(0.0, false, &img).result, GraspResult::kHeld);
  EXPECT_NO_THROW(robot.drop_in_bag());
  EXPECT_NE(robot.status_json().find("\"bagged\":1"), std::string::npos) << robot.status_json();
}

// Issue 11, items that leave: the antiseptic tube held across its middle, 9 mm
// from the fingertips, creeps toward them as the tilted views turn it, and on the
// way down into the bag it slid out of them. It lay in the bag, yet drop_in_bag
// reported a grip lost on the way and the tube was counted lost (work seed 1,
// cluttered #1; 6 such losses in 398 work-seed checkouts, 5 in the 70 of the
// evaluation seed). Slipped out above the bag's opening, it is in the bag.
TEST(PhysicsCatalogueTest, ATubeThatSlipsOutAboveTheBagIsInTheBag) {
  SimRobot robot(noiseless_main_catalogue());
  ASSERT_EQ(lift_tube_held_across(robot), GraspResult::kHeld);
  ColorImage img;
  // Six tilted views: the tube is 48 mm out when the hand is over the bag (the
  // pads end at 42 mm) and slips out on the way down.
  for (int k = 0; k < 6; ++k)
    ASSERT_EQ(robot.present(k * M_PI / 4, CHECKOUT_PRESENT_TILTED, &img).result,
              GraspResult::kHeld);
  EXPECT_NO_THROW(robot.drop_in_bag());
  EXPECT_NE(robot.status_json().find("\"bagged\":1"), std::string::npos) << robot.status_json();
}

// Issue 11, never wrong: the blister plasters (85 x 55 x 9 mm, 14 g) held across
// their length and last seen flipped with the wrist at 90 deg: drop_in_bag kept
// that pose, so the closing axis was vertical at the bag; opened, the carton lay
// on the lower finger and rode away with it, lost, though the runner had charged
// it (robot_sim cluttered, evaluation seed, session 7). Dropped from any view, it
// is in the bag.
TEST(PhysicsCatalogueTest, AThinCartonLastSeenFromAnyViewGoesIntoTheBag) {
  for (const auto& [wrist, flipped] : {std::pair{0.0, false}, std::pair{M_PI / 2, true}}) {
    SimRobot robot(noiseless_main_catalogue());
    lay_down(robot, "blister_plasters", Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())));
    Outcome o = robot.execute_grasp(testing::top_down_grasp({0.6, 0.0, 0.004}, 0.085, 0.006));
    ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
    ASSERT_EQ(robot.lift().result, GraspResult::kHeld);
    ColorImage img;
    ASSERT_EQ(robot.present(wrist, flipped, &img).result, GraspResult::kHeld);
    EXPECT_NO_THROW(robot.drop_in_bag());
    EXPECT_NE(robot.status_json().find("\"bagged\":1"), std::string::npos)
        << "wrist " << wrist << (flipped ? " flipped: " : ": ") << robot.status_json();
  }
}

// Issue 11, item 1: a cylinder lying across the pads with its label facing one
// of them. A quarter turn about the closing axis stood it on its end with the
// label still facing the closing axis, where the next top-down grasp's pads
// are again. The place-back rolls it about its own axis instead.
TEST(PhysicsCatalogueTest, ALyingCylinderPlacedBackIsRolledAboutItsAxis) {
  SimRobot robot(noiseless_main_catalogue());
  // Axis along x (the pads' width axis of a top-down grasp closing along y), the
  // label (the item's local +x) facing +y.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const double r = lay_down(robot, "cotton_rounds", q);
  World& w = robot.world();
  ASSERT_GT((w.item_pose(0).linear() * Eigen::Vector3d::UnitX()).y(), 0.99);
  Outcome o = robot.execute_grasp(testing::top_down_grasp({0.6, 0.0, r}, 2 * r, r));
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  ASSERT_EQ(robot.lift().result, GraspResult::kHeld);
  o = robot.place_back();
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  const Eigen::Matrix3d after = w.item_pose(0).linear();
  EXPECT_LT(std::abs(after.col(2).z()), 0.2)
      << "the cylinder no longer lies: " << after.col(2).transpose();
  // The label at least 30 deg off the horizontal: no longer under a pad.
  EXPECT_GT(std::abs(after.col(0).z()), 0.5) << "label direction " << after.col(0).transpose();
  EXPECT_FALSE(robot.table_empty());
}

// A flat carton standing on its long edge, grasped from above across its 14 mm:
// the pads press on its two largest faces, one of them its label's. Held with the
// honest grip from its weight (20 N; at 40 N the soft pads let it creep until the
// label showed), no view reads, and a quarter turn about the closing axis only
// stands it on its short edge, the same faces at the next grasp's pads (work seeds
// with the hold: 25 pad-hidden paracetamol scans at 15-35 mm between the pads).
// Rolled about the pads' width axis, it tips over onto one of the faces they held.
TEST(PhysicsCatalogueTest, AFlatCartonStandingOnItsEdgeIsLaidFlatWhenPlacedBack) {
  // name, thickness, height standing on its long edge (label on -z in both).
  const std::vector<std::tuple<std::string, double, double>> cartons = {
      {"paracetamol_16", 0.014, 0.050}, {"blister_plasters", 0.009, 0.055}};
  for (const auto& [name, thick, tall] : cartons) {
    SCOPED_TRACE(name);
    SimRobot robot(noiseless_main_catalogue());
    SceneSpec s;
    s.items = {name};
    robot.reset_scene(s);
    World& w = robot.world();
    // Long side along x (the pads' width axis of a grasp closing along y), the
    // label's normal along y (toward a pad).
    const Eigen::Quaterniond on_edge(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
    w.set_item_pose(0, make_pose({0.6, 0.0, tall / 2 + 0.0005}, on_edge));
    settle(w, 2.0);
    ASSERT_GT(std::abs(w.item_pose(0).linear().col(2).y()), 0.95) << "it did not stay on its edge";
    Outcome o =
        robot.execute_grasp(testing::top_down_grasp({0.6, 0.0, tall - 0.015}, thick, 0.015));
    ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
    ASSERT_EQ(robot.lift().result, GraspResult::kHeld);
    robot.hold_with(20);
    o = robot.place_back();
    ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
    const Eigen::Matrix3d after = w.item_pose(0).linear();
    EXPECT_GT(std::abs(after.col(2).z()), 0.9)
        << "the carton does not lie flat: its faces' normal " << after.col(2).transpose();
    EXPECT_FALSE(robot.table_empty());
  }
}

// The 620 g soda bottle, held lying after a scan and placed back: the hand lowers
// it until the wrist feels the table. A descent that started at full speed pushed
// the bottle's inertia up into the wrist, which read as the table: the hand let go
// 25 cm up, and the bottle rolled 53 cm to the table's edge, out of the head
// camera's view (evaluation single #10 and #34, session 14).
TEST(PhysicsCatalogueTest, AHeavyBottlePlacedBackIsLetGoOnTheTable) {
  SimRobot robot(noiseless_main_catalogue());
  const Eigen::Quaterniond along_x(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const double r = lay_down(robot, "soda_bottle", along_x);
  World& w = robot.world();
  const Eigen::Vector3d start = w.item_pose(0).translation();
  Outcome o = robot.execute_grasp(testing::top_down_grasp({start.x(), start.y(), r}, 2 * r, r));
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  ASSERT_EQ(robot.lift().result, GraspResult::kHeld);
  ColorImage img;
  ASSERT_EQ(robot.present(0, CHECKOUT_PRESENT_UPRIGHT, &img).result, GraspResult::kHeld);
  o = robot.place_back();
  ASSERT_EQ(o.result, GraspResult::kHeld) << o.message;
  const Eigen::Vector3d end = w.item_pose(0).translation();
  EXPECT_LT((end - start).head<2>().norm(), 0.03)
      << "picked at " << start.transpose() << ", came to rest at " << end.transpose();
  EXPECT_FALSE(robot.table_empty());
}

// A lying bottle nudged sideways rolls to a stop within centimetres: the table
// resists rolling (world.cc). Without it (condim 4) it rolled on at two thirds of
// the nudge's speed, 10 cm in these 3 s, and in checkouts off the table's edge.
TEST(PhysicsCatalogueTest, ANudgedLyingBottleRollsToAStop) {
  SimRobot robot(noiseless_main_catalogue());
  const Eigen::Quaterniond along_x(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  lay_down(robot, "tums", along_x);
  World& w = robot.world();
  const Eigen::Vector3d start = w.item_pose(0).translation();
  const int dof = w.model()->nv - 6 * w.num_items();
  w.data()->qvel[dof + 1] = 0.05;  // 5 cm/s along y, across its axis
  w.step(1500);                    // 3 s
  const Eigen::Vector3d end = w.item_pose(0).translation();
  EXPECT_LT((end - start).norm(), 0.05) << "rolled from " << start.transpose() << " to " << end.transpose();
  EXPECT_LT(w.item_velocity(0).norm(), 0.002);
  EXPECT_GT(std::abs(end.y() - start.y()), 0.002) << "it did not move at all";
}

// The antiseptic cream tube lying with its label toward a pad, held across its
// middle (robot_sim's evaluation runs: 32 of 63 pad-hidden scans were this tube):
// upright, the camera looks at the pads and the tube's ends; flipped, at the
// fingertips' side. Only the tilted sweep (ABI 1.3) sees the flank beside the pad
// whole.
TEST(PhysicsCatalogueTest, ATubesLabelBesideAPadIsSeenOnlyTilted) {
  SimRobot robot(noiseless_main_catalogue());
  ASSERT_EQ(lift_tube_held_across(robot), GraspResult::kHeld);
  ColorImage img;
  const auto best_row = [&](int presentation, int step_deg) {
    double best = 0;
    for (int deg = 0; deg < 360; deg += step_deg) {
      EXPECT_EQ(robot.present(deg * M_PI / 180, presentation, &img).result, GraspResult::kHeld);
      const LabelSight s = label_sight(primitives_of(robot.world()), 0, robot.color_camera().pose(),
                                       robot.color_camera().model().k);
      best = std::max(best, s.best_row);
    }
    return best;
  };
  EXPECT_LT(best_row(0, 30), 1.0);
  EXPECT_LT(best_row(1, 90), 1.0);
  EXPECT_DOUBLE_EQ(best_row(2, 45), 1.0);
  EXPECT_THROW(robot.present(0, 3, &img), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::robot_sim
