// The grasp inference against gripper signals recorded from robot_sim
// (fixtures/robot_sim_signals.json, written by robot_sim_signals_test with
// CHECKOUT_RECORD_SIGNALS=<file>; each case carries what really happened).
#include "checkout/grasp_signals.h"

#include <gtest/gtest.h>

#include <fstream>

namespace checkout::runner {
namespace {

using nlohmann::json;

const json& fixtures() {
  static const json j = [] {
    std::ifstream in(CHECKOUT_SIGNAL_FIXTURES);
    if (!in) throw std::runtime_error("cannot read " CHECKOUT_SIGNAL_FIXTURES);
    return json::parse(in);
  }();
  return j;
}

const json& recorded(const std::string& name) {
  for (const auto& c : fixtures())
    if (c.at("case") == name) return c;
  throw std::runtime_error("no recorded case " + name);
}

int32_t result_of(const std::string& s) {
  if (s == "held") return CHECKOUT_GRASP_HELD;
  if (s == "missed") return CHECKOUT_GRASP_MISSED;
  if (s == "slipped") return CHECKOUT_GRASP_SLIPPED;
  if (s == "two_items") return CHECKOUT_GRASP_TWO_ITEMS;
  if (s == "collision") return CHECKOUT_GRASP_COLLISION;
  throw std::runtime_error("unknown result " + s);
}

GraspVerdict at_close(const json& c) {
  return judge_closed(signals_from_json(c.at("close")), c.at("spread_m").get<double>(),
                      GraspSignalConfig{});
}

GraspVerdict after_lift(const json& c) {
  return judge_holding(signals_from_json(c.at("lift")), signals_from_json(c.at("close")),
                       GraspSignalConfig{});
}

// Single-item closes recorded on work seeds 2-5 (the widest twelve and one
// typical per item): what the planner's spread error on one item looks like.
const json& single_item_closes() {
  static const json j = [] {
    std::ifstream in(CHECKOUT_SINGLE_ITEM_CLOSES);
    if (!in) throw std::runtime_error("cannot read " CHECKOUT_SINGLE_ITEM_CLOSES);
    return json::parse(in);
  }();
  return j.at("cases");
}

TEST(GraspSignals, OneItemIsNotTwoAlthoughTheFingersStopWiderThanThePlan) {
  int two_items = 0, old_two_items = 0;
  GraspSignalConfig old;
  old.two_items_extra_m = 0.006;  // the default before it was checked on these seeds
  for (const auto& c : single_item_closes()) {
    const checkout_gripper_signals s = signals_from_json(c.at("close"));
    const double spread = c.at("spread_m").get<double>();
    const GraspVerdict v = judge_closed(s, spread, GraspSignalConfig{});
    EXPECT_TRUE(v.result == CHECKOUT_GRASP_HELD || v.result == CHECKOUT_GRASP_TWO_ITEMS)
        << c.at("case") << ": " << v.reason;
    if (v.result == CHECKOUT_GRASP_TWO_ITEMS) {
      ++two_items;
      // The one false alarm left: cotton rounds closed 17.5 mm past the plan.
      EXPECT_EQ(c.at("item"), "cotton_rounds") << v.reason;
    }
    old_two_items += judge_closed(s, spread, old).result == CHECKOUT_GRASP_TWO_ITEMS;
  }
  EXPECT_EQ(two_items, 1);
  EXPECT_GE(old_two_items, 12);
}

TEST(GraspSignals, TwoItemsFromTheGripperOpening) {
  // A second item as thick as 15 mm beside a recorded single-item hold that closed
  // 11.8 mm past its plan: the fingers stop 26.8 mm past it.
  const json* widest = nullptr;
  for (const auto& c : single_item_closes())
    if (c.at("item") == "tums" && (!widest || c.at("extra_mm") > widest->at("extra_mm")))
      widest = &c;
  ASSERT_NE(widest, nullptr);
  json close = widest->at("close");
  close["opening_m"] = close["opening_m"].get<double>() + 0.015;
  close["opening_min_m"] = close["opening_m"];
  const GraspVerdict v =
      judge_closed(signals_from_json(close), widest->at("spread_m").get<double>(), {});
  EXPECT_EQ(v.result, CHECKOUT_GRASP_TWO_ITEMS) << v.reason;
  // The recorded card caught beside a 50 mm box adds 7.8 mm: less than one item's
  // spread error on these seeds, so the opening cannot tell it (the reader sees
  // two labels, or the bag gets both); a plan known to 6 mm would.
  const json& card = recorded("two_items_card");
  ASSERT_EQ(card.at("true_close"), "two_items");
  EXPECT_EQ(at_close(card).result, CHECKOUT_GRASP_HELD);
  GraspSignalConfig tight;
  tight.two_items_extra_m = 0.006;
  EXPECT_EQ(judge_closed(signals_from_json(card.at("close")), 0.05, tight).result,
            CHECKOUT_GRASP_TWO_ITEMS);
}

TEST(GraspSignals, ASlipFromTheOpeningDuringTheLift) {
  const json& c = recorded("slipped_kilo_box");
  ASSERT_EQ(c.at("true_lift"), "slipped");
  EXPECT_EQ(at_close(c).result, CHECKOUT_GRASP_HELD);
  const GraspVerdict v = after_lift(c);
  EXPECT_EQ(v.result, CHECKOUT_GRASP_SLIPPED) << v.reason;
}

TEST(GraspSignals, ASlipFromTheEffortAlone) {
  // robot_sim's servo keeps pushing at the stop, so its effort never drops: these
  // numbers are the recorded held lift with the effort of a gripper whose fingers
  // meet no resistance any more (a PR2's effort falls to its free-closing level).
  const json& c = recorded("held_small_box");
  json lift = c.at("lift");
  lift["effort_min_n"] = 0.2 * c.at("close").at("effort_n").get<double>();
  const GraspVerdict v =
      judge_holding(signals_from_json(lift), signals_from_json(c.at("close")), {});
  EXPECT_EQ(v.result, CHECKOUT_GRASP_SLIPPED) << v.reason;
  EXPECT_NE(v.reason.find("effort"), std::string::npos) << v.reason;
}

TEST(GraspSignals, MissedFromTheOpeningAndThePads) {
  const json& c = recorded("missed_beside");
  ASSERT_EQ(c.at("true_close"), "missed");
  EXPECT_EQ(at_close(c).result, CHECKOUT_GRASP_MISSED);
  // One pad pressed (the other finger in the air) is missed too.
  json one = recorded("held_small_box").at("close");
  one["pad_force_n"][1] = 0.0;
  EXPECT_EQ(judge_closed(signals_from_json(one), 0.05, {}).result, CHECKOUT_GRASP_MISSED);
}

TEST(GraspSignals, HeldAtCloseAndAfterTheLift) {
  const json& c = recorded("held_small_box");
  ASSERT_EQ(c.at("true_close"), "held");
  ASSERT_EQ(c.at("true_lift"), "held");
  EXPECT_EQ(at_close(c).result, CHECKOUT_GRASP_HELD) << at_close(c).reason;
  EXPECT_EQ(after_lift(c).result, CHECKOUT_GRASP_HELD) << after_lift(c).reason;
}

TEST(GraspSignals, CollisionFromTheDriversMotionFaultOrTheWrist) {
  const json& c = recorded("collision_on_top");
  ASSERT_EQ(c.at("true_close"), "collision");
  EXPECT_EQ(at_close(c).result, CHECKOUT_GRASP_COLLISION);
  json wrist = recorded("held_small_box").at("close");
  wrist["wrist_force_max_n"] = 55.0;
  EXPECT_EQ(judge_closed(signals_from_json(wrist), 0.05, {}).result, CHECKOUT_GRASP_COLLISION);
}

TEST(GraspSignals, EveryRecordedCaseAgreesWithWhatReallyHappened) {
  for (const auto& c : fixtures()) {
    if (c.at("case") == "two_items_card")
      continue;  // below the opening's resolution: see TwoItems above
    EXPECT_EQ(at_close(c).result, result_of(c.at("true_close"))) << c.at("case");
    if (c.contains("lift")) {
      EXPECT_EQ(after_lift(c).result, result_of(c.at("true_lift"))) << c.at("case");
    }
  }
}

TEST(GraspSignals, NothingMeasuredCannotBeJudged) {
  checkout_gripper_signals none{};
  EXPECT_FALSE(can_judge(none));
  EXPECT_TRUE(can_judge(signals_from_json(recorded("held_small_box").at("close"))));
}

TEST(GraspSignals, MalformedSignalsAndConfigAreNamed) {
  try {
    signals_from_json({{"opening_m", "wide"}, {"opening_min_m", 0.01}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("opening_m"), std::string::npos);
  }
  GraspSignalConfig c;
  apply_json({{"two_items_extra_m", 0.01}}, c);
  EXPECT_DOUBLE_EQ(c.two_items_extra_m, 0.01);
  EXPECT_DOUBLE_EQ(to_json(c)["two_items_extra_m"].get<double>(), 0.01);
  EXPECT_THROW(apply_json({{"slip_effort_fraction", 2.0}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"two_item_extra_m", 0.01}}, c), std::invalid_argument);
}

TEST(GraspSignals, TheHoldForceComesFromTheWeightTheWristFelt) {
  GraspSignalConfig c;
  checkout_gripper_signals lifted{};
  lifted.measured = CHECKOUT_SIGNAL_OPENING | CHECKOUT_SIGNAL_WRIST;
  lifted.wrist_force_n[2] = -6.0;
  EXPECT_EQ(hold_force_n(lifted, c), 0) << "off by default";
  apply_json({{"hold_safety", 2.0}, {"hold_min_n", 8.0}}, c);
  EXPECT_DOUBLE_EQ(to_json(c)["hold_safety"].get<double>(), 2.0);
  EXPECT_NEAR(hold_force_n(lifted, c), 2 * 6.0 / (2 * 0.3), 1e-9);
  lifted.wrist_force_n[2] = -0.3;  // a light tube: the least
  EXPECT_DOUBLE_EQ(hold_force_n(lifted, c), 8.0);
  lifted.measured = CHECKOUT_SIGNAL_OPENING;  // no wrist sensor: nothing to go by
  EXPECT_EQ(hold_force_n(lifted, c), 0);
  EXPECT_THROW(apply_json({{"hold_friction", 0.0}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"hold_friction", 3.0}}, c), std::invalid_argument);
}

TEST(GraspSignals, PadsPressingLessThanTheFingersPushMeanTheItemIsSqueezedOut) {
  GraspSignalConfig c;
  checkout_gripper_signals s{};
  s.measured = CHECKOUT_SIGNAL_EFFORT | CHECKOUT_SIGNAL_PADS;
  s.effort_n = 40;
  s.pad_force_n[0] = 40.7;  // a carton turning between the pads: one more, one less
  s.pad_force_n[1] = 39.3;
  EXPECT_FALSE(squeezed_out(s, c));
  s.pad_force_n[0] = s.pad_force_n[1] = 37.4;  // a roll held off its diameter
  EXPECT_TRUE(squeezed_out(s, c));
  apply_json({{"squeeze_pad_fraction", 0.0}}, c);
  EXPECT_FALSE(squeezed_out(s, c)) << "0 = never";
  EXPECT_THROW(apply_json({{"squeeze_pad_fraction", 1.5}}, c), std::invalid_argument);
  c = GraspSignalConfig{};
  s.measured = CHECKOUT_SIGNAL_PADS;  // no effort to compare with
  EXPECT_FALSE(squeezed_out(s, c));
}

TEST(GraspSignals, AnItemSqueezedOutBeforeIsHeldWithTwiceItsWeightsNeedWhenTheHoldIsOff) {
  GraspSignalConfig c;
  checkout_gripper_signals lifted{};
  lifted.measured = CHECKOUT_SIGNAL_WRIST;
  lifted.wrist_force_n[2] = -6.1;  // a 620 g bottle
  EXPECT_NEAR(squeezed_hold_force_n(lifted, c), 2 * 6.1 / (2 * 0.3), 1e-9);
  lifted.wrist_force_n[2] = -0.36;  // a 37 g tube: the least
  EXPECT_DOUBLE_EQ(squeezed_hold_force_n(lifted, c), 20.0);
  apply_json({{"hold_safety", 3.0}, {"hold_min_n", 1.0}}, c);  // the hold's own safety
  EXPECT_NEAR(squeezed_hold_force_n(lifted, c), 3 * 0.36 / (2 * 0.3), 1e-9);
  lifted.measured = 0;  // no wrist sensor: nothing to go by
  EXPECT_EQ(squeezed_hold_force_n(lifted, c), 0);
}

}  // namespace
}  // namespace checkout::runner
