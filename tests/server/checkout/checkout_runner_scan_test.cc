// The runner's cross-view barcode decision (scan_evidence.h) end to end: the
// scripted fake robot shows per wrist view what the fake reader reports.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "checkout/checkout_runner.h"
#include "server/ledger/ledger_test_util.h"
#include "server/checkout/runner_rig.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

const std::string kSoap = "05012345678900";   // in the catalogue
const std::string kPills = "04006381333931";  // in the catalogue
// The UPC-E plasters 00012345000065 are in the catalogue too.
const std::string kUnknown = "00012345678905";

RunnerConfig scan_config(bool read_while_moving = true) {
  RunnerConfig cfg;
  cfg.max_regrasps = 1;
  cfg.max_set_aside = 0;  // an unread item stops the checkout: its reason is the scan's
  cfg.read_while_moving = read_while_moving;
  return cfg;
}

// The shared rig with the three catalogue products and one regrasp per item.
struct Rig : testing::RunnerRig {
  explicit Rig(const json& items, bool read_while_moving = true)
      : Rig(json{{"items", items}}, read_while_moving, 0) {}
  Rig(const json& scene, bool read_while_moving, int)
      : Rig(scene, scan_config(read_while_moving)) {}
  Rig(const json& scene, const RunnerConfig& cfg) : RunnerRig(scene, cfg) {
    std::ofstream(dir / "cat.json") << R"([{"gtin":"5012345678900","name":"Soap","price_cents":199},
                                           {"gtin":"4006381333931","name":"Pills","price_cents":450},
                                           {"gtin":"0012345000065","name":"Plasters","price_cents":99}])";
    ledger.seed_catalogue(dir / "cat.json", "EUR");
  }
};

json read(const std::string& gtin, const std::string& verdict, int confirmations,
          const std::string& sym = "EAN-13") {
  return json::array({gtin, verdict, confirmations, sym});
}

TEST(CheckoutRunnerScan, AOneFrameMisreadIsNotCharged) {
  // View 0: one decoder misreads the soap as the pills (several crops of one
  // frame); views 1 and 2 read the soap with both decoders.
  Rig rig(json::array({{{"gtin", kSoap},
                        {"view_reads",
                         {{"0", json::array({read(kPills, "accepted", 1)})},
                          {"1", json::array({read(kSoap, "accepted", 2)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kSoap});
}

TEST(CheckoutRunnerScan, AMisreadOnlyOneFrameSawIsNeverChargedEvenAlone) {
  // The misread is all there is: no second view confirms it; the item is
  // regrasped until its bound and then needs a person, with nothing charged.
  Rig rig(json::array({{{"gtin", kSoap},
                        {"read_views", json::array()},
                        {"view_reads", {{"3", json::array({read(kPills, "accepted", 1)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("one view only"));
  EXPECT_TRUE(rig.charged().empty());
}

// Tilted views 25 and 26 are wrist 0-30 deg and 30-60 deg (the fake rounds to 30
// deg); the tilted sweep's 45 deg steps visit 26 (45 deg) but never 25.
json read_once_then_beside(const std::string& gtin, int beside_confirmations) {
  return json::array({{{"gtin", kSoap},
                       {"read_views", json::array()},
                       {"view_reads",
                        {{"26", json::array({read(gtin, "accepted", 1)})},
                         {"25", json::array({read(gtin, "accepted", beside_confirmations)})}}}}});
}

int confirming_views(testing::RunnerRig& rig) {
  const auto events = rig.ledger.events(rig.id, 0);
  return static_cast<int>(std::count_if(events.begin(), events.end(), [](const auto& e) {
    return e.type == "scan.view" && e.payload.value("confirming", false);
  }));
}

TEST(CheckoutRunnerScan, AReadingNoOtherViewConfirmedGetsViewsBesideIt) {
  // The tilted view at 45 deg reads the soap with one decoder only, and no other
  // planned view reads it: the views at 45 +- 22 deg come before a place-back, and
  // the one at 23 deg reads it with both decoders.
  Rig rig(json{{"items", read_once_then_beside(kSoap, 2)}}, scan_config());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kSoap});
  EXPECT_EQ(r.regrasps, 0);
  EXPECT_EQ(confirming_views(rig), 2);
}

TEST(CheckoutRunnerScan, WithoutViewsBesideALoneReadingTheItemIsPlacedBack) {
  RunnerConfig cfg = scan_config();
  cfg.confirm_views = 0;
  Rig rig(json{{"items", read_once_then_beside(kSoap, 2)}}, cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("one view only"));
  EXPECT_TRUE(rig.charged().empty());
  EXPECT_EQ(confirming_views(rig), 0);
}

TEST(CheckoutRunnerScan, OneDecoderBesideALoneReadingConfirmsNothing) {
  // A misread seen at 45 deg and again one decoder's at 23 deg: a look a few
  // degrees away may repeat a misread; only both decoders count there.
  Rig rig(json{{"items", read_once_then_beside(kPills, 1)}}, scan_config());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_TRUE(rig.charged().empty());
  EXPECT_GT(confirming_views(rig), 0);
}

TEST(CheckoutRunnerScan, ConflictingViewsGoToNeedsAttention) {
  Rig rig(json::array({{{"gtin", kSoap},
                        {"view_reads",
                         {{"0", json::array({read(kUnknown, "accepted", 2)})},
                          {"1", json::array({read(kSoap, "accepted", 2)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("conflicting"));
  EXPECT_TRUE(rig.charged().empty());
  const auto f = rig.ledger.failures(rig.id);
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f.back().kind, "conflicting_barcodes");
  EXPECT_TRUE(f.back().needs_attention);
}

TEST(CheckoutRunnerScan, AnUnknownGtinIsConfirmedByASecondView) {
  Rig rig(json::array({{{"gtin", kUnknown},
                        {"read_views", json::array()},
                        {"view_reads",
                         {{"0", json::array({read(kUnknown, "accepted", 2)})},
                          {"2", json::array({read(kUnknown, "unconfirmed", 1)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kUnknown});
  // Views 0, 1 (nothing) and 2 were looked at before the charge.
  const auto events = rig.ledger.events(rig.id, 0);
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const auto& e) { return e.type == "scan.view"; }),
            3);
}

TEST(CheckoutRunnerScan, AnUnknownGtinNoSecondViewConfirmsIsAnUnknownItem) {
  Rig rig(json::array({{{"gtin", kUnknown},
                        {"read_views", json::array()},
                        {"view_reads", {{"0", json::array({read(kUnknown, "accepted", 2)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("unknown item"));
  EXPECT_TRUE(rig.charged().empty());
  EXPECT_EQ(rig.ledger.failures(rig.id).back().kind, "unknown_item");
}

TEST(CheckoutRunnerScan, OneDecodersUnknownGtinInOneViewIsAMisreadAndTheScanGoesOn) {
  // View 1 misreads the soap, once, by one decoder, as a code not in the
  // catalogue; the last upright view (330 deg) reads its own label. Taken as an
  // unknown item, the scan stopped 4 views after the misread and asked a person.
  Rig rig(json::array({{{"gtin", kSoap},
                        {"read_views", {11}},
                        {"view_reads", {{"1", json::array({read(kUnknown, "accepted", 1)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kSoap});
  EXPECT_TRUE(rig.failure_kinds().empty());
}

TEST(CheckoutRunnerScan, AKnownProductBothDecodersReadIsChargedOnOneView) {
  Rig rig(json::array({{{"gtin", kPills},
                        {"read_views", json::array()},
                        {"view_reads", {{"0", json::array({read(kPills, "accepted", 2)})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kPills});
}

TEST(CheckoutRunnerScan, AWeakSymbologyNeedsASecondView) {
  const std::string upce = "00012345000065";
  Rig rig(json::array({{{"gtin", upce},
                        {"read_views", json::array()},
                        {"view_reads",
                         {{"0", json::array({read(upce, "accepted", 2, "UPC-E")})},
                          {"3", json::array({read(upce, "accepted", 1, "UPC-E")})}}}}}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{upce});
  const auto events = rig.ledger.events(rig.id, 0);
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const auto& e) { return e.type == "scan.view"; }),
            4);
}

// ---- reading view k while the wrist turns to view k + 1 (scan_loop.h) ---------

// What a run decided, and from what: enough to tell two runs apart.
json decisions(Rig& rig, const RunResult& r) {
  json views = json::array();
  for (const json& v : rig.events_of("scan.view")) views.push_back({v["view"], v["reads"]});
  return {{"state", r.state}, {"reason", r.reason},        {"charged", rig.charged()},
          {"failures", rig.failure_kinds()}, {"views", views}, {"attempts", r.grasp_attempts}};
}

TEST(CheckoutRunnerScan, ReadingWhileMovingDecidesAsReadingInTurn) {
  // Every scripted scan above, and an item whose label shows only after a
  // regrasp: the same reads in the same order, the same lines and failures.
  const std::vector<json> scripts = {
      json::array({{{"gtin", kSoap},
                    {"view_reads",
                     {{"0", json::array({read(kPills, "accepted", 1)})},
                      {"1", json::array({read(kSoap, "accepted", 2)})}}}}}),
      json::array({{{"gtin", kSoap},
                    {"read_views", json::array()},
                    {"view_reads", {{"3", json::array({read(kPills, "accepted", 1)})}}}}}),
      json::array({{{"gtin", kSoap},
                    {"view_reads",
                     {{"0", json::array({read(kUnknown, "accepted", 2)})},
                      {"1", json::array({read(kSoap, "accepted", 2)})}}}}}),
      json::array({{{"gtin", kUnknown},
                    {"read_views", json::array()},
                    {"view_reads",
                     {{"0", json::array({read(kUnknown, "accepted", 2)})},
                      {"2", json::array({read(kUnknown, "unconfirmed", 1)})}}}}}),
      json::array({{{"gtin", kPills}, {"read_views", {14, 15}}, {"readable_after_regrasps", 1}},
                   {{"gtin", kSoap}, {"read_views", {23}}, {"spot", 1}}}),
  };
  for (const json& items : scripts) {
    Rig in_turn(items, false), moving(items, true);
    const RunResult a = in_turn.run(), b = moving.run();
    EXPECT_EQ(decisions(in_turn, a), decisions(moving, b)) << items.dump();
  }
}

const json kHeld = {{"opening_m", 0.05}, {"pad_force_n", {20.0, 20.0}}};
const json kSlipped = {{"opening_m", 0.001}, {"pad_force_n", {0.0, 0.0}}};

TEST(CheckoutRunnerScan, ASlipInTheTurnAfterADecidingViewChargesNothing) {
  // View 0 reads the pills with both decoders: a known product, charged on one
  // view. The wrist is already turning to view 1 when that read decides, and the
  // pills slip in that turn: they are no longer in the hand, so the decision of
  // view 0 is dropped and the item is grasped again.
  const json scene = {{"signals", true},
                      {"items", {{{"gtin", kPills}, {"read_views", {0}}, {"present_signals", {kHeld, kSlipped}}}}}};
  Rig rig(scene, true, 0);
  const RunResult r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.grasp_attempts, 2);
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kPills});  // once, from the second grasp
  EXPECT_THAT(rig.failure_kinds(), ::testing::ElementsAre("slipped"));
  const auto slipped = rig.events_of("item.slipped");
  ASSERT_EQ(slipped.size(), 1u);
  EXPECT_THAT(slipped[0].value("not_charged", ""), HasSubstr(kPills));
  // Its view 0 is on record before the slip, as it was read first.
  const auto types = rig.event_types();
  const auto first_view = std::find(types.begin(), types.end(), "scan.view");
  ASSERT_NE(first_view, types.end());
  EXPECT_LT(first_view - types.begin(), std::find(types.begin(), types.end(), "item.slipped") - types.begin());

  // Read in turn, view 0 charges before the wrist moves: no second present, no slip.
  Rig in_turn(scene, false, 0);
  EXPECT_EQ(in_turn.run().grasp_attempts, 1);
  EXPECT_EQ(in_turn.charged(), std::vector<std::string>{kPills});
  EXPECT_TRUE(in_turn.failure_kinds().empty());
}

TEST(CheckoutRunnerScan, AStopWaitsForTheViewInFlightAndPlacesTheItemBack) {
  // Cancel arrives with the first view on record; by then view 1 is being read.
  // The stop waits for that read, records it, and puts the item back unsold.
  Rig rig(json::array({{{"gtin", kSoap}, {"read_views", {5, 6}}}}));
  auto sub = rig.bus.subscribe(rig.id, "", [&](const ledger::Event& e) {
    if (e.type == "scan.view") rig.control.request_cancel();
  });
  const RunResult r = rig.run();
  EXPECT_EQ(r.state, "canceled");
  EXPECT_TRUE(rig.charged().empty());
  const auto views = rig.events_of("scan.view");
  ASSERT_EQ(views.size(), 2u);
  EXPECT_EQ(views[1]["view"], 1);
  const auto back = rig.events_of("item.placed_back");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0]["why"], "cancel");
}

TEST(CheckoutRunnerScan, AStopWhoseViewInFlightDecidesChargesItFirst) {
  // The same stop when the view in flight reads the soap with both decoders: that
  // view was taken before the stop was seen, and its read decides, so the item is
  // charged and bagged and the checkout is canceled after (read in turn, the stop
  // would have come before view 1 was taken).
  Rig rig(json::array({{{"gtin", kSoap}, {"read_views", {1}}}}));
  auto sub = rig.bus.subscribe(rig.id, "", [&](const ledger::Event& e) {
    if (e.type == "scan.view") rig.control.request_cancel();
  });
  const RunResult r = rig.run();
  EXPECT_EQ(r.state, "canceled");
  EXPECT_EQ(rig.charged(), std::vector<std::string>{kSoap});
  EXPECT_EQ(rig.events_of("item.bagged").size(), 1u);
  EXPECT_TRUE(rig.events_of("item.placed_back").empty());
}

// ---- the grip that holds a lifted item (ABI 1.4 set_grip_force) --------------

// Holds with twice the weight's need (hold_safety 2, at mu 0.3), at least 8 N.
RunnerConfig hold_config() {
  RunnerConfig cfg = scan_config();
  cfg.signals.hold_safety = 2;
  cfg.signals.hold_min_n = 8;
  return cfg;
}

// The lift's signals: holding 50 mm at the grasp's 40 N, the wrist carrying
// `weight_n`.
json lifted_weighing(double weight_n) {
  return {{"opening_m", 0.05},
          {"effort_n", 40.0},
          {"pad_force_n", {40.0, 40.0}},
          {"wrist_force_n", {0.0, 0.0, -weight_n}}};
}

TEST(CheckoutRunnerScan, ALiftedItemIsHeldWithAForceFromItsWeight) {
  // A 620 g bottle (6.1 N): 2 x 6.1 / (2 x 0.3) = 20.3 N per finger; a 37 g tube
  // (0.36 N) at the least, 8 N.
  Rig rig(json{{"signals", true},
               {"items",
                {{{"gtin", kSoap}, {"lift_signals", {lifted_weighing(6.1)}}},
                 {{"gtin", kPills}, {"lift_signals", {lifted_weighing(0.36)}}}}}},
          hold_config());
  const RunResult r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 2);
  const auto grips = rig.events_of("item.grip");
  ASSERT_EQ(grips.size(), 2u);
  EXPECT_NEAR(grips[0]["weight_n"].get<double>(), 6.1, 1e-9);
  EXPECT_NEAR(grips[0]["force_n"].get<double>(), 20.33, 0.01);
  EXPECT_NEAR(grips[1]["force_n"].get<double>(), 8.0, 1e-9);
  const json holds = json::parse(rig.driver.status_json())["holds_n"];
  ASSERT_EQ(holds.size(), 2u);
  EXPECT_NEAR(holds[0].get<double>(), 20.33, 0.01);
}

TEST(CheckoutRunnerScan, TheSlipRuleExpectsTheEffortOfTheHoldNotOfTheGrasp) {
  // Held at 8 N after closing at 40 N, the fingers' effort is 8 N while
  // presenting: no slip (against the grasp's 40 N it would be one). An effort
  // that then falls below half the hold's is one.
  Rig held(json{{"signals", true}, {"items", {{{"gtin", kSoap}}}}}, hold_config());
  EXPECT_EQ(held.run().state, "completed");
  EXPECT_TRUE(held.failure_kinds().empty());
  ASSERT_EQ(held.events_of("item.grip").size(), 1u);

  const json falling = {{"opening_m", 0.05}, {"effort_n", 3.0}, {"pad_force_n", {3.0, 3.0}}};
  Rig slipped(
      json{{"signals", true}, {"items", {{{"gtin", kSoap}, {"present_signals", {falling}}}}}},
      hold_config());
  slipped.run();
  EXPECT_EQ(slipped.failure_kinds(), std::vector<std::string>{"slipped"});
  const auto events = slipped.events_of("item.slipped");
  ASSERT_FALSE(events.empty());
  EXPECT_THAT(events[0].dump(), HasSubstr("effort fell from 8.0 N to 3.0 N"));
}

// Pads pressing 37.4 N each while the fingers push 40 N: the item sits on a
// slope between them.
json squeezed_signals(double weight_n) {
  return {{"opening_m", 0.05},
          {"effort_n", 40.0},
          {"pad_force_n", {37.4, 37.4}},
          {"wrist_force_n", {0.0, 0.0, -weight_n}}};
}

TEST(CheckoutRunnerScan, AnItemSqueezedOutOfTheHandIsSetDownAndGraspedAgain) {
  // Squeezed after the lift: set down before any view. Squeezed in the second
  // view (1): set down after it, before the view that would read it (2). Each
  // time the next grasp of that item holds it with its weight's force (the
  // fake's wrist feels 2 N: 2 x 2 / 0.6 = 6.7 N, so the least, 20 N), and it is
  // read and bagged, once.
  const json firm = {{"opening_m", 0.05},
                     {"effort_n", 40.0},
                     {"pad_force_n", {40.0, 40.0}},
                     {"wrist_force_n", {0.0, 0.0, -0.36}}};
  Rig rig(json{{"signals", true},
               {"items",
                {{{"gtin", kSoap}, {"lift_signals", {squeezed_signals(6.1)}}},
                 {{"gtin", kPills},
                  {"read_views", {2}},
                  {"lift_signals", {firm}},
                  {"present_signals", {firm, squeezed_signals(0.36)}}}}}},
          scan_config());
  const RunResult r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(rig.charged(), (std::vector<std::string>{kSoap, kPills}));
  EXPECT_EQ(rig.failure_kinds(), (std::vector<std::string>{"squeezed_out", "squeezed_out"}));
  const auto squeezed = rig.events_of("item.squeezed");
  ASSERT_EQ(squeezed.size(), 2u);
  EXPECT_EQ(squeezed[0]["after"], "lift");
  EXPECT_EQ(squeezed[1]["after"], "view 1");
  const auto put = rig.events_of("item.placed_back");
  ASSERT_EQ(put.size(), 2u);
  EXPECT_THAT(put[0]["why"].get<std::string>(),
              HasSubstr("squeezed out of the hand after the lift: the pads pressed 37.4 N "
                        "against the fingers' 40.0 N"));
  const auto grips = rig.events_of("item.grip");
  ASSERT_EQ(grips.size(), 2u);
  for (const json& g : grips) {
    EXPECT_EQ(g["why"], "squeezed out of a grasp before");
    EXPECT_DOUBLE_EQ(g["force_n"].get<double>(), 20.0);
  }
  EXPECT_EQ(json::parse(rig.driver.status_json())["holds_n"].size(), 2u);
}

TEST(CheckoutRunnerScan, PadsPressingAsTheFingersPushOrTheRuleOffLeaveTheItemInHand) {
  Rig firm(json{{"signals", true}, {"items", {{{"gtin", kSoap}}}}}, scan_config());
  EXPECT_EQ(firm.run().state, "completed");
  EXPECT_TRUE(firm.events_of("item.squeezed").empty());

  RunnerConfig off = scan_config();
  off.signals.squeeze_pad_fraction = 0;
  Rig rig(json{{"signals", true},
               {"items", {{{"gtin", kSoap}, {"lift_signals", {squeezed_signals(6.1)}}}}}},
          off);
  EXPECT_EQ(rig.run().state, "completed");
  EXPECT_TRUE(rig.events_of("item.squeezed").empty());
  EXPECT_TRUE(rig.failure_kinds().empty());
}

TEST(CheckoutRunnerScan, ByDefaultTheItemIsHeldWithTheGraspsForce) {
  Rig rig(json{{"signals", true}, {"items", {{{"gtin", kSoap}}}}}, scan_config());
  EXPECT_EQ(rig.run().state, "completed");
  EXPECT_TRUE(rig.events_of("item.grip").empty());
  EXPECT_TRUE(json::parse(rig.driver.status_json())["holds_n"].empty());
}

}  // namespace
}  // namespace checkout::runner
