#include "checkout/checkout_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <tuple>

#include "server/ledger/ledger_test_util.h"
#include "server/checkout/runner_rig.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

using Rig = testing::RunnerRig;

json items_scene(std::vector<json> items) { return {{"items", items}}; }

json item(const std::string& gtin, json extra = json::object()) {
  extra["gtin"] = gtin;
  return extra;
}

TEST(CheckoutRunner, ClearsATableOfReadableItems) {
  Rig rig(items_scene({item("05012345678900"), item("00012345678905", {{"read_views", {4, 5}}})}));
  std::ofstream(rig.dir / "cat.json") << R"([{"gtin":"5012345678900","name":"Soap","price_cents":199}])";
  rig.ledger.seed_catalogue(rig.dir / "cat.json", "EUR");
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 2);
  const auto items = rig.ledger.line_items(rig.id);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].gtin14, "05012345678900");
  EXPECT_EQ(items[0].name, "Soap");
  EXPECT_EQ(items[0].price_cents, 199);
  EXPECT_EQ(items[1].gtin14, "00012345678905");
  EXPECT_FALSE(items[1].price_cents);
  EXPECT_EQ(rig.ledger.checkout(rig.id)->state, "completed");
  EXPECT_TRUE(rig.failure_kinds().empty());
  // Every step is an event, seq without gaps; artifacts exist for grasps and barcodes.
  const auto events = rig.ledger.events(rig.id, 0);
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].seq, static_cast<int64_t>(i + 1));
  EXPECT_TRUE(std::filesystem::exists(rig.dir / "artifacts" / rig.id / "grasp-0001.png"));
  EXPECT_TRUE(std::filesystem::exists(rig.dir / "artifacts" / rig.id / "barcode-0002.png"));
}

TEST(CheckoutRunner, RetriesAMissedGraspAndASlip) {
  Rig rig(items_scene({item("05012345678900", {{"grasps", {"missed"}}, {"lifts", {"slipped"}}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 1);
  EXPECT_EQ(r.grasp_attempts, 3);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("missed", "slipped"));
}

TEST(CheckoutRunner, RegraspsWhenTheGripperHidesTheBarcode) {
  Rig rig(items_scene({item("05012345678900", {{"readable_after_regrasps", 1}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.regrasps, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("barcode_not_found"));
  const auto t = rig.event_types();
  EXPECT_EQ(std::count(t.begin(), t.end(), "item.placed_back"), 1);
  // 12 wrist views + 4 after the flip before giving up on the first grasp.
  EXPECT_GE(std::count(t.begin(), t.end(), "scan.view"), 16);
}

// Flipped, a wrist roll only turns the hidden face in the image: that sweep has a
// step of its own.
TEST(CheckoutRunner, TheFlippedSweepTurnsTheWristAtItsOwnStep) {
  RunnerConfig cfg;
  cfg.max_regrasps = 0;
  cfg.max_set_aside = 0;  // one scan: the item is not set aside and grasped again
  cfg.tilt = false;
  cfg.flip_step_deg = 120;
  Rig rig(items_scene({item("05012345678900", {{"read_views", json::array()}})}), cfg);
  rig.run();
  std::vector<std::pair<bool, int>> places;
  for (const auto& v : rig.events_of("scan.view"))
    places.emplace_back(v["flipped"].get<bool>(), v["wrist_deg"].get<int>());
  std::vector<std::pair<bool, int>> expected;
  for (int deg = 0; deg < 360; deg += 30) expected.emplace_back(false, deg);
  for (int deg : {0, 120, 240}) expected.emplace_back(true, deg);
  EXPECT_EQ(places, expected);
}

// After the flipped sweep, the tilted one (ABI 1.3 drivers): here only tilted
// views show the code (fake_robot's views 27 and 29: tilted, wrist 90 and 135 deg;
// a read counts once a second view confirms it).
TEST(CheckoutRunner, TheTiltedSweepFollowsTheFlipAndCanRead) {
  Rig rig(items_scene({item("05012345678900", {{"read_views", {27, 29}}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.regrasps, 0);
  std::vector<std::tuple<bool, bool, int>> places;
  for (const auto& v : rig.events_of("scan.view"))
    places.emplace_back(v["flipped"].get<bool>(), v.value("tilted", false), v["wrist_deg"].get<int>());
  // 12 upright, 4 flipped, then tilted at 0, 45, 90 and 135 deg, where it read.
  ASSERT_EQ(places.size(), 20u);
  EXPECT_EQ(places[12], std::make_tuple(true, false, 0));
  EXPECT_EQ(places[16], std::make_tuple(false, true, 0));
  EXPECT_EQ(places[17], std::make_tuple(false, true, 45));
  EXPECT_EQ(places[18], std::make_tuple(false, true, 90));
  EXPECT_EQ(places[19], std::make_tuple(false, true, 135));
  const auto added = rig.events_of("item.added");
  ASSERT_EQ(added.size(), 1u);
  EXPECT_EQ(added[0]["view"]["tilted"], true);
  // Without the tilt, or with a driver before ABI 1.3, no view reads it.
  RunnerConfig no_tilt;
  no_tilt.tilt = false;
  no_tilt.max_set_aside = 0;
  Rig off(items_scene({item("05012345678900", {{"read_views", {27, 29}}})}), no_tilt);
  EXPECT_EQ(off.run().state, "needs_attention");
  Rig old(items_scene({item("05012345678900", {{"read_views", {27, 29}}})}), no_tilt, "fake_robot_abi11");
  EXPECT_EQ(old.run().state, "needs_attention");
  for (const auto& v : old.events_of("scan.view")) EXPECT_FALSE(v.contains("tilted"));
}

TEST(CheckoutRunner, AnItemThatNeverReadsNeedsAPerson) {
  RunnerConfig cfg;
  cfg.max_regrasps = 2;
  cfg.max_set_aside = 0;  // the bound's own stop (checkout_runner_set_aside_test.cc)
  Rig rig(items_scene({item("05012345678900", {{"read_views", json::array()}})}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("no barcode read"));
  EXPECT_EQ(r.regrasps, 3);
  const auto c = rig.ledger.checkout(rig.id);
  EXPECT_EQ(c->state, "needs_attention");
  const auto f = rig.ledger.failures(rig.id);
  ASSERT_FALSE(f.empty());
  EXPECT_TRUE(f.back().needs_attention);
}

// Two items whose labels each need two place-backs, the robot turning to the
// other item after every place-back: per item that is 2 regrasps, within a bound
// of 2, although four happen in a row since the last bagged item.
TEST(CheckoutRunner, RegraspBoundsFollowTheItemNotTheSequence) {
  RunnerConfig cfg;
  cfg.max_regrasps = 2;
  const json a = item("05012345678900", {{"readable_after_regrasps", 2}, {"next_after_place_back", true}});
  const json b = item("04006381333931",
                      {{"readable_after_regrasps", 2}, {"next_after_place_back", true}, {"spot", 2}});
  Rig rig(items_scene({a, b}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 2);
  EXPECT_EQ(r.regrasps, 4);

  // On one spot the same four place-backs are one item's, beyond the bound.
  RunnerConfig one = cfg;
  one.same_item_radius_m = 1.0;
  Rig same(items_scene({a, b}), one);
  const auto s = same.run();
  EXPECT_EQ(s.state, "needs_attention");
  EXPECT_THAT(s.reason, HasSubstr("no barcode read after 2 regrasps"));
}

TEST(CheckoutRunner, AttemptsWithoutProgressAreBoundedAcrossItems) {
  RunnerConfig cfg;
  cfg.max_attempts_without_progress = 5;
  const json never = json{{"read_views", json::array()}, {"next_after_place_back", true}};
  json b = never;
  b["spot"] = 2;
  Rig rig(items_scene({item("05012345678900", never), item("04006381333931", b)}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("5 grasp attempts without bagging an item"));
  EXPECT_EQ(r.grasp_attempts, 5);
}

// Read and sold, then lost on the way to the bag and found on the table again:
// the first sale is voided, so the item is charged once.
TEST(CheckoutRunner, AnItemDroppedBeforeTheBagIsNotChargedTwice) {
  Rig rig(items_scene({item("05012345678900", {{"drop_faults", 1}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("driver_fault"));
  const auto lines = rig.ledger.line_items(rig.id);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_FALSE(lines[0].voids_line.has_value());
  ASSERT_TRUE(lines[1].voids_line.has_value());
  EXPECT_EQ(*lines[1].voids_line, lines[0].line_no);
  EXPECT_FALSE(lines[2].voids_line.has_value());
  const auto t = rig.event_types();
  EXPECT_EQ(std::count(t.begin(), t.end(), "item.voided"), 1);
  EXPECT_EQ(std::count(t.begin(), t.end(), "item.bagged"), 1);
}

TEST(CheckoutRunner, TwoItemsLiftedArePutBackAndRetried) {
  Rig rig(items_scene({item("05012345678900", {{"lifts", {"two_items"}}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("two_items"));
}

TEST(CheckoutRunner, ADriverFaultIsRecordedAndRetriedWithinBounds) {
  Rig rig(items_scene({item("05012345678900", {{"fault_on_grasp", 1}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  ASSERT_THAT(rig.failure_kinds(), ElementsAre("driver_fault"));
  EXPECT_THAT(rig.ledger.failures(rig.id)[0].message, HasSubstr("scripted fault"));
}

TEST(CheckoutRunner, RepeatedFaultsNeedAPerson) {
  RunnerConfig cfg;
  cfg.max_driver_faults = 1;
  Rig rig(items_scene({item("05012345678900", {{"fault_on_grasp", 5}})}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("driver or plugin failed"));
}

TEST(CheckoutRunner, GraspFailuresAreBounded) {
  RunnerConfig cfg;
  cfg.max_grasp_failures = 3;
  cfg.max_set_aside = 0;
  Rig rig(items_scene({item("05012345678900", {{"grasps", {"missed", "missed", "missed", "missed"}}})}), cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.grasp_attempts, 3);
}

TEST(CheckoutRunner, CancelIsHonouredAtTheNextSafePoint) {
  Rig rig(items_scene({item("05012345678900")}));
  rig.control.request_cancel();
  const auto r = rig.run();
  EXPECT_EQ(r.state, "canceled");
  EXPECT_EQ(r.items, 0);
  EXPECT_EQ(rig.ledger.checkout(rig.id)->state, "canceled");
}

TEST(CheckoutRunner, EventsAreAnnouncedAfterTheyAreDurable) {
  Rig rig(items_scene({item("05012345678900")}));
  std::vector<int64_t> seen;
  bool all_durable = true;
  auto sub = rig.bus.subscribe(rig.id, "", [&](const ledger::Event& e) {
    seen.push_back(e.seq);
    // A second connection sees the row already: it was committed before publish.
    all_durable = all_durable && rig.ledger.events(rig.id, e.seq - 1, 1).size() == 1;
  });
  rig.run();
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(all_durable);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_EQ(seen[i], seen[i - 1] + 1);
}

// ---- decisions from what a robot senses (issue 10) ---------------------------

json signals_scene(std::vector<json> items) { return {{"signals", true}, {"items", items}}; }

TEST(CheckoutRunner, TheTableIsClearWhenTheDepthFrameShowsNothingAboveIt) {
  Rig rig(signals_scene({}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.grasp_attempts, 0);
  const auto clear = rig.events_of("table.clear");
  ASSERT_EQ(clear.size(), 1u);
  EXPECT_EQ(clear[0]["by"], "depth_frame");
  EXPECT_EQ(rig.events_of("scene.captured").at(0)["table"]["clear"], true);
}

TEST(CheckoutRunner, TwoItemsAreJudgedFromTheOpeningNotTheDriversWord) {
  // The driver leaves the verdict open; the fingers stopped 40 mm wider than the
  // planned 50 mm spread: two items, whatever the script's "held" says.
  Rig rig(signals_scene(
      {item("05012345678900",
            {{"close_signals", {{{"opening_m", 0.09}, {"pad_force_n", {20.0, 20.0}}}}}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("two_items"));
  const auto executed = rig.events_of("grasp.executed");
  ASSERT_EQ(executed.size(), 2u);
  EXPECT_EQ(executed[0]["result"], "two_items");
  EXPECT_NEAR(executed[0]["signals"]["opening_m"].get<double>(), 0.09, 1e-9);
  EXPECT_FALSE(executed[0].contains("message"));  // the driver's prose is not evidence
}

TEST(CheckoutRunner, ASlipIsJudgedFromTheSignalsWhilePresenting) {
  Rig rig(signals_scene(
      {item("05012345678900",
            {{"read_views", {5, 6}},  // two frames: one frame's read is not charged
             {"present_signals",
              {{{"opening_m", 0.05}, {"opening_min_m", 0.001}, {"pad_force_n", {0.0, 0.0}}}}}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("slipped"));
  EXPECT_EQ(rig.events_of("item.slipped").size(), 1u);
}

TEST(CheckoutRunner, SignalsAndVerdictsGiveTheSameRunForTheSameScript) {
  const json it =
      item("05012345678900", {{"grasps", {"missed", "collision"}}, {"lifts", {"slipped"}}});
  Rig by_verdict(items_scene({it}));
  Rig by_signals(signals_scene({it}));
  const auto a = by_verdict.run(), b = by_signals.run();
  EXPECT_EQ(a.state, "completed");
  EXPECT_EQ(b.state, a.state);
  EXPECT_EQ(b.grasp_attempts, a.grasp_attempts);
  EXPECT_THAT(by_signals.failure_kinds(), ElementsAre("missed", "collision", "slipped"));
  EXPECT_EQ(by_signals.failure_kinds(), by_verdict.failure_kinds());
}

TEST(CheckoutRunner, AfterBaggingEverythingAClearTableCompletes) {
  Rig rig(signals_scene({item("05012345678900"), item("00012345678905", {{"spot", 2}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 2);
  EXPECT_TRUE(rig.failure_kinds().empty());
}

TEST(CheckoutRunner, AnUnknownCameraPoseFallsBackToThePlannerFindingNothing) {
  json scene = signals_scene({item("05012345678900")});
  scene["camera_pose"] = "unknown";
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 1);
  const auto clear = rig.events_of("table.clear");
  ASSERT_EQ(clear.size(), 1u);
  EXPECT_EQ(clear[0]["by"], "planner");
  EXPECT_THAT(clear[0]["why"].get<std::string>(), HasSubstr("camera pose unknown"));
  EXPECT_EQ(rig.events_of("scene.captured").at(0)["table"]["camera_pose"], "unknown");
}

TEST(CheckoutRunner, AnAbi10DriverIsJudgedByItsOwnVerdicts) {
  Rig rig(items_scene({item("05012345678900", {{"grasps", {"missed"}}})}), {}, "fake_robot_abi10");
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("missed"));
  EXPECT_EQ(rig.events_of("grasp.executed").at(0)["by"], "driver");
}

}  // namespace
}  // namespace checkout::runner
