// The runner's clutter edges (issue 11) end to end against the scripted fake
// robot: a label the pads hide again and again, and a table where nothing is
// graspable until the items are pushed apart.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "checkout/checkout_runner.h"
#include "server/checkout/runner_rig.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Rig = testing::RunnerRig;

const std::string kSoap = "05012345678900";

json scene(json item, bool signals = true) {
  item["gtin"] = kSoap;
  return {{"signals", signals}, {"items", json::array({item})}};
}

TEST(CheckoutRunnerClutter, LabelHiddenTwiceByTheSameFacesIsReadAcrossAnotherPair) {
  // The 5 cm grasp (the planner's best, along the item) covers the label. Placed
  // back, the item offers the same best grasp again: taking it would hide the
  // label a second time, and a third, until the regrasp bound.
  Rig rig(scene({{"hidden_by_spread", {0.05}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 1);
  EXPECT_EQ(r.regrasps, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("barcode_not_found"));
  const auto planned = rig.events_of("grasp.planned");
  ASSERT_EQ(planned.size(), 2u);
  EXPECT_EQ(planned[0]["face_pair"]["axis"], "along");
  EXPECT_FALSE(planned[0].contains("prefer"));
  // The second grasp is across the other pair, passing over the best one.
  EXPECT_DOUBLE_EQ(planned[1]["grasp"]["spread"].get<double>(), 0.04);
  EXPECT_EQ(planned[1]["face_pair"]["axis"], "across");
  ASSERT_TRUE(planned[1].contains("prefer"));
  EXPECT_EQ(planned[1]["prefer"]["passed_over"], 1);
  EXPECT_EQ(planned[1]["prefer"]["tried"].at(0)["width_m"], 0.05);
  // The 24 views that read nothing (12, 4 flipped, 8 tilted) are pictures beside
  // the grasp overlays.
  const auto placed = rig.events_of("item.placed_back");
  ASSERT_EQ(placed.size(), 1u);
  ASSERT_EQ(placed[0]["views"].size(), 24u);
  EXPECT_TRUE(std::filesystem::exists(rig.dir / "artifacts" / rig.id /
                                      placed[0]["views"][0].get<std::string>()));
}

TEST(CheckoutRunnerClutter, WhenEveryPairWasTriedTheBestGraspIsTakenAgainWithinTheBound) {
  // Both pairs hide the label: the runner falls back to the best grasp and the
  // regrasp bound ends it, with a reason a person can act on.
  RunnerConfig cfg;
  cfg.max_regrasps = 2;
  // The fake's five grasps lie 5 cm apart; here all are on the one item.
  cfg.same_item_radius_m = 0.25;
  cfg.max_set_aside = 0;
  Rig rig(scene({{"hidden_by_spread", {0.05, 0.04}}}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("no barcode read after 2 regrasps"));
  const auto planned = rig.events_of("grasp.planned");
  ASSERT_EQ(planned.size(), 3u);
  EXPECT_DOUBLE_EQ(planned[1]["grasp"]["spread"].get<double>(), 0.04);
  EXPECT_DOUBLE_EQ(planned[2]["grasp"]["spread"].get<double>(), 0.05);
}

TEST(CheckoutRunnerClutter, PushWhenNothingIsGraspable) {
  // Two items touching: one outline too wide for the hand, no grasp found. One
  // push separates them. At spot 1, clear of the frame's border.
  Rig rig(scene({{"pushes_to_separate", 1}, {"spot", 1}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("no_grasp"));
  const auto pushed = rig.events_of("scene.pushed");
  ASSERT_EQ(pushed.size(), 1u);
  // Across the outline (8 x 8 px, 8 cm), from outside it, low on the item.
  const json& plan = pushed[0]["plan"];
  EXPECT_GT(plan["distance_m"].get<double>(), plan["outline"]["width_m"].get<double>());
  EXPECT_GT(plan["start"][2].get<double>(), 0.0);
  EXPECT_LT(plan["start"][2].get<double>(), plan["outline"]["top_m"].get<double>());
  EXPECT_TRUE(pushed[0].contains("signals"));
  EXPECT_EQ(json::parse(rig.driver.status_json())["pushes"], 1);
}

TEST(CheckoutRunnerClutter, AnItemTheFrameCutsIsPushedIntoView) {
  // At spot 0 the outline starts at the frame's first column: the item may go on
  // out of view, so the push comes from beyond that border, along the frame's rows.
  Rig rig(scene({{"pushes_to_separate", 1}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  const auto pushed = rig.events_of("scene.pushed");
  ASSERT_EQ(pushed.size(), 1u);
  const json& plan = pushed[0]["plan"];
  EXPECT_EQ(plan["end"], "into_view");
  EXPECT_GT(plan["outline"]["cut_px"].get<int>(), 3);
  // The fake's column u lies at base y = (16 - u) cm: the first column is the +y
  // border, so the push goes toward -y, from beyond it.
  EXPECT_NEAR(plan["direction"][1].get<double>(), -1, 0.05);
  EXPECT_GT(plan["start"][1].get<double>(), plan["outline"]["cut_centre"][1].get<double>());
}

TEST(CheckoutRunnerClutter, OnlyCollidingGraspsPushTheItemsApartFirstThenTheGraspIsTried) {
  // Two items 2 px (2 cm) apart: fake_planner's grasps on the first are not
  // collision-free. The runner pushes (twice: the fake's push leaves them where
  // they are), then tries the colliding grasp, which holds here.
  json a{{"gtin", kSoap}, {"column", 4}, {"patch_px", {3, 8}}};
  json b{{"gtin", kSoap}, {"column", 9}, {"patch_px", {3, 8}}};
  Rig rig({{"signals", true}, {"show_all_items", true}, {"items", {a, b}}});
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 2);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("no_grasp", "no_grasp"));
  EXPECT_THAT(rig.ledger.failures(rig.id)[0].message,
              HasSubstr("every grasp found collides with a neighbour"));
  EXPECT_EQ(rig.events_of("scene.pushed").size(), 2u);
  EXPECT_EQ(json::parse(rig.driver.status_json())["pushes"], 2);
}

TEST(CheckoutRunnerClutter, PushesAreBoundedAndThenAPersonIsAsked) {
  Rig rig(scene({{"pushes_to_separate", 10}, {"spot", 1}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("no grasp found on a table that is not empty (after 2 pushes"));
  EXPECT_EQ(rig.events_of("scene.pushed").size(), 2u);
  // The two pushes go to the two ends of the outline.
  EXPECT_EQ(rig.events_of("scene.pushed")[0]["plan"]["end"], "far");
  EXPECT_EQ(rig.events_of("scene.pushed")[1]["plan"]["end"], "near");
  EXPECT_EQ(json::parse(rig.driver.status_json())["pushes"], 2);
}

TEST(CheckoutRunnerClutter, ADriverWithoutPushIsNeverAskedToPush) {
  // An ABI 1.1 driver: the fake aborts if its (missing) push were called.
  Rig rig(scene({{"pushes_to_separate", 1}}), {}, "fake_robot_abi11");
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("no grasp found on a table that is not empty ["));
  EXPECT_TRUE(rig.events_of("scene.pushed").empty());
}

}  // namespace
}  // namespace checkout::runner
