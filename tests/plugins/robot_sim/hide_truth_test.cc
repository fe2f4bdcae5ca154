// No runner decision reads simulator truth: the same scripted scene, run by the
// server's CheckoutRunner through the real plugins, gives the same events whether
// robot_sim hands out its true state (outcomes naming items, status lists,
// table_empty) or hides all of it (hide_truth).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "checkout/checkout_runner.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::runner {
namespace {

using nlohmann::json;

// The events of one single-item checkout, without the plugins' wall-clock timings.
std::vector<json> run_checkout(bool hide_truth, std::string* state) {
  ledger::testing::TempDir dir;
  host::PluginHost host({CHECKOUT_PLUGIN_DIR});
  ledger::Ledger ledger(dir / "ledger.db");
  host::RobotDriver driver(host.load("robot_sim", CHECKOUT_KIND_ROBOT_DRIVER),
                           json{{"noise_seed", 5}, {"hide_truth", hide_truth}}.dump());
  host::GraspPlanner planner(host.load("grasp_klingbeil", CHECKOUT_KIND_GRASP_PLANNER), "{}");
  host::BarcodeReader reader(host.load("barcode_retail", CHECKOUT_KIND_BARCODE_READER), "{}");
  driver.reset_scene(R"({"scenario": "single", "seed": 11})");
  Journal journal(ledger, nullptr);
  RunnerConfig cfg;
  cfg.wait_on_needs_attention = false;
  cfg.wrist_step_deg = 120;  // three views and no flip: a short run
  cfg.flip = false;
  cfg.max_regrasps = 1;
  cfg.max_attempts_without_progress = 4;
  CheckoutRunner runner(journal, RunnerPlugins{driver, planner, reader}, cfg);
  const std::string id = ledger.create_checkout("sim", json::object(), "EUR", std::nullopt, "");
  RunControl control;
  *state = runner.run(id, control).state;
  std::vector<json> out;
  for (const auto& e : ledger.events(id, 0)) {
    json p = e.payload;
    p.erase("timing");
    p.erase("report");
    out.push_back({{"type", e.type}, {"payload", p}});
  }
  if (hide_truth) {
    // And the plugin really hid it.
    EXPECT_EQ(json::parse(driver.status_json()).count("on_table"), 0u);
    EXPECT_THROW(driver.table_empty(), host::PluginError);
  }
  return out;
}

TEST(HideTruth, RunnerBehaviourIsTheSameWithTruthHidden) {
  std::string open_state, hidden_state;
  const std::vector<json> open = run_checkout(false, &open_state);
  const std::vector<json> hidden = run_checkout(true, &hidden_state);
  EXPECT_EQ(hidden_state, open_state);
  ASSERT_EQ(hidden.size(), open.size());
  for (size_t i = 0; i < open.size(); ++i) EXPECT_EQ(hidden[i], open[i]) << "event " << i;
  // The run did something worth comparing: a grasp was executed and judged.
  bool executed = false;
  for (const auto& e : open) executed = executed || e["type"] == "grasp.executed";
  EXPECT_TRUE(executed);
}

}  // namespace
}  // namespace checkout::runner
