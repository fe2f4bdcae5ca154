#include "checkout/lane_manager.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "server/ledger/ledger_test_util.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

LaneConfig fake_lane(const std::string& name, const std::string& driver = "fake_robot") {
  LaneConfig c;
  c.name = name;
  c.robot_driver = {driver, {{"delay_ms", 0}}};
  c.grasp_planner = {"fake_planner"};
  c.barcode_reader = {"fake_reader"};
  return c;
}

json scene(std::vector<json> items, int delay_ms = 0) { return {{"items", items}, {"delay_ms", delay_ms}}; }

// Waits (bounded) until the checkout reaches `state`; returns the last state seen.
std::string wait_state(ledger::Ledger& l, const std::string& id, const std::string& state) {
  std::string s;
  for (int i = 0; i < 500; ++i) {
    s = l.checkout(id)->state;
    if (s == state) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return s;
}

struct Lanes {
  explicit Lanes(std::vector<LaneConfig> lanes = {fake_lane("lane-1")})
      : host({CHECKOUT_FAKE_PLUGIN_DIR}), ledger(dir / "ledger.db") {
    RunnerConfig cfg;
    cfg.max_regrasps = 0;
    manager = std::make_unique<LaneManager>(ledger, bus, host, std::move(lanes), cfg);
  }
  ledger::testing::TempDir dir;
  host::PluginHost host;
  ledger::Ledger ledger;
  EventBus bus;
  std::unique_ptr<LaneManager> manager;
};

TEST(LaneManager, RunsACheckoutToCompletion) {
  Lanes t;
  const json req{{"lane", "lane-1"}, {"scene", scene({{{"gtin", "05012345678900"}}})}};
  const auto s = t.manager->start("lane-1", req, "key-1", "h1");
  ASSERT_EQ(s.kind, StartOutcome::Kind::created);
  t.manager->wait_idle("lane-1");
  EXPECT_EQ(t.ledger.checkout(s.checkout_id)->state, "completed");
  EXPECT_EQ(t.ledger.line_items(s.checkout_id).size(), 1u);
}

TEST(LaneManager, IdempotencyKeyReplaysOrRefuses) {
  Lanes t;
  const json req{{"lane", "lane-1"}, {"scene", scene({})}};
  const auto a = t.manager->start("lane-1", req, "key-1", "h1");
  t.manager->wait_idle("lane-1");
  const auto b = t.manager->start("lane-1", req, "key-1", "h1");
  EXPECT_EQ(b.kind, StartOutcome::Kind::replayed);
  EXPECT_EQ(b.checkout_id, a.checkout_id);
  const auto c = t.manager->start("lane-1", req, "key-1", "h2");
  EXPECT_EQ(c.kind, StartOutcome::Kind::key_mismatch);
}

TEST(LaneManager, ABusyLaneRefusesASecondCheckout) {
  Lanes t;
  const json slow{{"lane", "lane-1"}, {"scene", scene({{{"gtin", "05012345678900"}}}, 50)}};
  const auto a = t.manager->start("lane-1", slow, "k1", "h1");
  const auto b = t.manager->start("lane-1", slow, "k2", "h2");
  EXPECT_EQ(b.kind, StartOutcome::Kind::lane_busy);
  EXPECT_EQ(b.checkout_id, a.checkout_id);
  EXPECT_EQ(t.manager->start("lane-9", slow, "k3", "h3").kind, StartOutcome::Kind::unknown_lane);
  t.manager->wait_idle("lane-1");
}

TEST(LaneManager, NeedsAttentionWaitsForAPersonThenResumesOrCancels) {
  Lanes t;
  const json req{{"lane", "lane-1"},
                 {"scene", scene({{{"gtin", "05012345678900"}, {"read_views", json::array()}},
                                  {{"gtin", "00012345678905"}}})}};
  const auto s = t.manager->start("lane-1", req, "k1", "h1");
  EXPECT_EQ(wait_state(t.ledger, s.checkout_id, "needs_attention"), "needs_attention");
  EXPECT_EQ(t.manager->lanes()[0].state, "needs_attention");
  EXPECT_THAT(t.manager->lanes()[0].message, HasSubstr("no barcode"));
  EXPECT_EQ(t.manager->cancel(s.checkout_id), CancelOutcome::accepted);
  t.manager->wait_idle("lane-1");
  EXPECT_EQ(t.ledger.checkout(s.checkout_id)->state, "canceled");
  EXPECT_EQ(t.manager->cancel(s.checkout_id), CancelOutcome::already_final);
  EXPECT_EQ(t.manager->cancel("co_nope"), CancelOutcome::not_found);
}

TEST(LaneManager, AResumedCheckoutGoesOnWithTheNextItem) {
  Lanes t;
  // The item only reads after one place-back: with max_regrasps 0 the first
  // place-back needs a person, who resumes, and the next attempt reads.
  const json req{{"lane", "lane-1"},
                 {"scene", scene({{{"gtin", "05012345678900"}, {"readable_after_regrasps", 1}}})}};
  const auto s = t.manager->start("lane-1", req, "k1", "h1");
  ASSERT_EQ(wait_state(t.ledger, s.checkout_id, "needs_attention"), "needs_attention");
  EXPECT_FALSE(t.manager->resume("co_nope", "pharmacist"));
  EXPECT_TRUE(t.manager->resume(s.checkout_id, "pharmacist"));
  t.manager->wait_idle("lane-1");
  const auto c = t.ledger.checkout(s.checkout_id);
  EXPECT_EQ(c->state, "completed");
  EXPECT_EQ(c->item_count, 1);
  bool recorded = false;
  for (const auto& e : t.ledger.events(s.checkout_id, 0))
    recorded = recorded || (e.type == "resume.requested" && e.payload["by"] == "pharmacist");
  EXPECT_TRUE(recorded);
}

TEST(LaneManager, CancelMidRunStopsAtASafePoint) {
  Lanes t;
  std::vector<json> items(5, json{{"gtin", "05012345678900"}});
  const auto s = t.manager->start("lane-1", {{"lane", "lane-1"}, {"scene", scene(items, 20)}}, "k1", "h1");
  EXPECT_EQ(wait_state(t.ledger, s.checkout_id, "executing"), "executing");
  EXPECT_EQ(t.manager->cancel(s.checkout_id), CancelOutcome::accepted);
  t.manager->wait_idle("lane-1");
  const auto c = t.ledger.checkout(s.checkout_id);
  EXPECT_EQ(c->state, "canceled");
  EXPECT_LT(c->item_count, 5);
}

TEST(LaneManager, InterruptedCheckoutsAreClosedAsAbortedKeepingItems) {
  ledger::testing::TempDir dir;
  std::string id;
  {
    ledger::Ledger l(dir / "ledger.db");
    id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
    l.append_event(id, "checkout.state", {{"state", "executing"}});
    ledger::LineItemInput li;
    li.gtin14 = "05012345678900";
    li.symbology = "EAN-13";
    li.raw_text = "5012345678900";
    l.append_line_item(id, li);
  }
  host::PluginHost host({CHECKOUT_FAKE_PLUGIN_DIR});
  ledger::Ledger l(dir / "ledger.db");
  EventBus bus;
  LaneManager m(l, bus, host, {fake_lane("lane-1")}, {});
  EXPECT_EQ(m.recover_interrupted(), std::vector<std::string>{id});
  EXPECT_EQ(l.checkout(id)->state, "aborted");
  EXPECT_EQ(l.line_items(id).size(), 1u);
  EXPECT_TRUE(m.recover_interrupted().empty());
}

TEST(LaneManager, ALaneWithABadPluginIsOutOfServiceAndOthersWork) {
  Lanes t({fake_lane("lane-1"), fake_lane("lane-2", "no_such_driver")});
  const auto lanes = t.manager->lanes();
  ASSERT_EQ(lanes.size(), 2u);
  EXPECT_EQ(lanes[0].state, "idle");
  EXPECT_EQ(lanes[1].state, "fault");
  EXPECT_THAT(lanes[1].message, HasSubstr("no_such_driver"));
  const auto s = t.manager->start("lane-2", {{"lane", "lane-2"}}, "", "");
  EXPECT_EQ(s.kind, StartOutcome::Kind::lane_out_of_service);
  bool reported = false;
  for (const auto& p : t.manager->plugins()) reported = reported || (p.name == "no_such_driver" && !p.loaded);
  EXPECT_TRUE(reported);
  EXPECT_EQ(t.manager->start("lane-1", {{"lane", "lane-1"}}, "", "").kind, StartOutcome::Kind::created);
  t.manager->wait_idle("lane-1");
}

}  // namespace
}  // namespace checkout::runner
