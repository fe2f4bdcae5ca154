// The runner test rig: the scripted fakes (tests/fakes/fake_scripted_robot.cc)
// loaded through the real plugin host, a real ledger in a temporary folder, and
// the server's CheckoutRunner. Shared by the runner's test files.
#ifndef CHECKOUT_TESTS_SERVER_CHECKOUT_RUNNER_RIG_H_
#define CHECKOUT_TESTS_SERVER_CHECKOUT_RUNNER_RIG_H_

#include <memory>
#include <string>
#include <vector>

#include "checkout/checkout_runner.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::runner::testing {

struct RunnerRig {
  /// `scene` is the fake robot's config (fake_scripted_robot.cc); the runner never
  /// waits for a person and writes its artifacts under the temporary folder.
  explicit RunnerRig(const nlohmann::json& scene, RunnerConfig cfg = {},
                     const std::string& robot = "fake_robot")
      : host({CHECKOUT_FAKE_PLUGIN_DIR}),
        ledger(dir / "ledger.db"),
        driver(host.load(robot, CHECKOUT_KIND_ROBOT_DRIVER), scene.dump()),
        planner(host.load("fake_planner", CHECKOUT_KIND_GRASP_PLANNER), "{}"),
        reader(host.load("fake_reader", CHECKOUT_KIND_BARCODE_READER), "{}"),
        journal(ledger, &bus) {
    cfg.wait_on_needs_attention = false;
    cfg.artifacts_root = dir / "artifacts";
    runner = std::make_unique<CheckoutRunner>(journal, RunnerPlugins{driver, planner, reader}, cfg);
    id = ledger.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  }
  RunResult run() { return runner->run(id, control); }
  std::vector<std::string> failure_kinds() {
    std::vector<std::string> k;
    for (const auto& f : ledger.failures(id)) k.push_back(f.kind);
    return k;
  }
  std::vector<nlohmann::json> events_of(const std::string& type) {
    std::vector<nlohmann::json> out;
    for (const auto& e : ledger.events(id, 0))
      if (e.type == type) out.push_back(e.payload);
    return out;
  }
  std::vector<std::string> event_types() {
    std::vector<std::string> t;
    for (const auto& e : ledger.events(id, 0)) t.push_back(e.type);
    return t;
  }
  /// GTINs of the ledger lines, in order (voids included as lines of their own).
  std::vector<std::string> charged() {
    std::vector<std::string> g;
    for (const auto& li : ledger.line_items(id)) g.push_back(li.gtin14);
    return g;
  }

  ledger::testing::TempDir dir;
  host::PluginHost host;
  ledger::Ledger ledger;
  host::RobotDriver driver;
  host::GraspPlanner planner;
  host::BarcodeReader reader;
  EventBus bus;
  Journal journal;
  RunControl control;
  std::unique_ptr<CheckoutRunner> runner;
  std::string id;
};

}  // namespace checkout::runner::testing

#endif  // CHECKOUT_TESTS_SERVER_CHECKOUT_RUNNER_RIG_H_
