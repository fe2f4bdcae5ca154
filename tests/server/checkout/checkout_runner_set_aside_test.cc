// An item whose own bound is used up is set aside on the table and the checkout
// goes on with the others (set_aside.h), against the scripted fake robot.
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

const std::string kUnread = "05012345678900", kReadable = "04006381333931",
                  kOther = "00012345678905";

// Items on spots 0 and 2 (16 cm apart), each seen, a grasp taking the one under
// it. fake_planner's grasps lie at 0, 5, ... 20 cm from the left patch, so after
// the left item is set aside (the 6 cm around its last grasp) the grasp 15 cm
// along takes the right one, and those past it grasp nothing.
json two_items(json left, json right) {
  left["spot"] = 0;
  right["spot"] = 2;
  for (json* j : {&left, &right}) (*j)["patch_px"] = {5, 5};  // square: no long axis
  return {{"show_all_items", true}, {"grasp_picks_nearest", true}, {"items", {left, right}}};
}

RunnerConfig one_regrasp() {
  RunnerConfig cfg;
  cfg.max_regrasps = 1;
  return cfg;
}

TEST(CheckoutRunnerSetAside, AnItemThatNeverReadsIsSetAsideAndTheOtherIsBagged) {
  Rig rig(two_items({{"gtin", kUnread}, {"read_views", json::array()}}, {{"gtin", kReadable}}),
          one_regrasp());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.charged(), ElementsAre(kReadable));
  EXPECT_THAT(r.reason, HasSubstr("nothing left to grasp but the items set aside"));
  EXPECT_THAT(r.reason, HasSubstr("1 item set aside on the table for a person to scan: no barcode "
                                  "read after 1 regrasps"));
  const auto aside = rig.events_of("item.set_aside");
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(aside[0]["kind"], "barcode_not_found");
  // Never grasped again: no grasp chosen after it lies within its radius.
  const double x = aside[0]["spot_m"][0], y = aside[0]["spot_m"][1], radius = aside[0]["radius_m"];
  const auto planned = rig.events_of("grasp.planned");
  int after = 0;
  for (size_t i = 2; i < planned.size(); ++i) {
    if (!planned[i].contains("grasp")) continue;
    const json& p = planned[i]["grasp"]["position"];
    EXPECT_GT(std::hypot(p[0].get<double>() - x, p[1].get<double>() - y), radius) << i;
    ++after;
  }
  EXPECT_GE(after, 1);
  // Recorded along the way, not as the stop; the stop is its own kind.
  const auto f = rig.ledger.failures(rig.id);
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f.back().kind, "set_aside");
  EXPECT_TRUE(f.back().needs_attention);
  int set_aside_failures = 0;
  for (const auto& x : f) set_aside_failures += x.message.find(": set aside") != std::string::npos;
  EXPECT_EQ(set_aside_failures, 1);
}

TEST(CheckoutRunnerSetAside, WithNoneAllowedTheFirstUnreadItemStopsTheCheckout) {
  RunnerConfig cfg = one_regrasp();
  cfg.max_set_aside = 0;
  Rig rig(two_items({{"gtin", kUnread}, {"read_views", json::array()}}, {{"gtin", kReadable}}),
          cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 0);
  EXPECT_THAT(r.reason, HasSubstr("no barcode read after 1 regrasps"));
  EXPECT_TRUE(rig.events_of("item.set_aside").empty());
}

TEST(CheckoutRunnerSetAside, AnItemWhoseGraspsAllFailIsSetAsideToo) {
  RunnerConfig cfg;
  cfg.max_grasp_failures = 2;
  Rig rig(two_items({{"gtin", kUnread}, {"grasps", {"slipped", "slipped"}}}, {{"gtin", kReadable}}),
          cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(rig.charged(), ElementsAre(kReadable));
  // The first set aside is the item that slipped; the fake's grasps past the
  // bagged one then grasp nothing (missed), which bounds a second "item".
  const auto aside = rig.events_of("item.set_aside");
  ASSERT_GE(aside.size(), 1u);
  EXPECT_EQ(aside[0]["kind"], "slipped");
  EXPECT_THAT(r.reason, HasSubstr("2 grasps failed on this item (last: slipped)"));
}

TEST(CheckoutRunnerSetAside, TheBoundOnItemsSetAsideStopsTheCheckout) {
  // Both unread: the first is set aside, the second's bound then needs a person,
  // who hears of both.
  RunnerConfig cfg = one_regrasp();
  cfg.max_set_aside = 1;
  Rig rig(two_items({{"gtin", kUnread}, {"read_views", json::array()}},
                    {{"gtin", kOther}, {"read_views", json::array()}}),
          cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 0);
  EXPECT_EQ(rig.events_of("item.set_aside").size(), 1u);
  EXPECT_THAT(r.reason, HasSubstr("no barcode read after 1 regrasps; 1 item set aside"));
}

TEST(CheckoutRunnerSetAside, AnUnknownItemWaitsForAPersonWhileTheOtherIsBagged) {
  // One view accepts a GTIN that is not in the catalogue (a misread, or a product
  // the pharmacy does not sell) and no later view confirms it: never charged, a
  // person decides, but the checkout bags the other item first.
  const json unknown = {{"0", json::array({json::array({kOther, "accepted", 2, "EAN-13"})})}};
  Rig rig(two_items({{"gtin", kOther}, {"read_views", json::array()}, {"view_reads", unknown}},
                    {{"gtin", kReadable}}),
          one_regrasp());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(rig.charged(), ElementsAre(kReadable));
  const auto aside = rig.events_of("item.set_aside");
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(aside[0]["kind"], "unknown_item");
  EXPECT_THAT(r.reason, HasSubstr("1 item set aside on the table for a person to scan: unknown item: " + kOther));
}

TEST(CheckoutRunnerSetAside, ATableClearOfAnItemSetAsideIsNeverCompleted) {
  // The item set aside leaves the table while the other is lifted; with the
  // recounts' thresholds out of reach only the set-aside list knows of it.
  RunnerConfig cfg = one_regrasp();
  cfg.fell.gone_share = 10;
  cfg.fell.placed_back_gone_share = 10;
  cfg.fell.gone_volume_m3 = 1;
  Rig rig(two_items({{"gtin", kUnread}, {"read_views", json::array()}},
                    {{"gtin", kReadable}, {"neighbour_falls_at", "lift"}}),
          cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(rig.charged(), ElementsAre(kReadable));
  EXPECT_THAT(r.reason, HasSubstr("the table is clear, but 1 item set aside"));
  EXPECT_EQ(rig.failure_kinds().back(), "item_fell");
}

}  // namespace
}  // namespace checkout::runner
