// checkout-sim's lanes: trials run side by side on simulated cells of their own
// must end exactly as they do one after another (real binary, real plugins).
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ledger/ledger.h"

namespace {

namespace fs = std::filesystem;

nlohmann::json run_sim(const fs::path& dir, int lanes) {
  const fs::path json = dir / ("lanes" + std::to_string(lanes) + ".json");
  const std::string cmd =
      std::string(CHECKOUT_BINARY_DIR) +
      "/bin/checkout-sim checkout --scenario single --trials 3 --seed 4 --lanes " +
      std::to_string(lanes) + " --ledger " + (dir / "ledger.sqlite").string() +
      std::to_string(lanes) + " --json " + json.string() + " > " + (dir / "log.txt").string() +
      " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json);
  nlohmann::json trials = nlohmann::json::parse(in);
  // Checkout ids are the ledger's own; everything else is the trial's outcome.
  for (auto& t : trials) t.erase("checkout_id");
  return trials;
}

TEST(CheckoutExperiment, TwoLanesEndEveryTrialAsOneLaneDoes) {
  const fs::path dir =
      fs::temp_directory_path() / ("checkout_experiment_test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const nlohmann::json one = run_sim(dir, 1), two = run_sim(dir, 2);
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(two.size(), 3u);
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i]["trial"], static_cast<int>(i));
    EXPECT_EQ(one[i], two[i]) << "trial " << i;
  }
  fs::remove_all(dir);
}

// One single-item trial with `flags`; returns the exit code, the log and the
// types of the ledger events of its checkout (none when it did not run).
struct SimRun {
  int rc = -1;
  std::string log;
  std::vector<std::string> event_types;
};

SimRun run_one(const fs::path& dir, const std::string& name, const std::string& flags) {
  SimRun out;
  const fs::path json = dir / (name + ".json"), ledger = dir / (name + ".sqlite"),
                 log = dir / (name + ".log");
  const std::string cmd =
      std::string(CHECKOUT_BINARY_DIR) +
      "/bin/checkout-sim checkout --scenario single --trials 1 --seed 4 --lanes 1 --ledger " +
      ledger.string() + " --json " + json.string() + " " + flags + " > " + log.string() + " 2>&1";
  out.rc = std::system(cmd.c_str());
  std::ifstream lin(log);
  out.log.assign(std::istreambuf_iterator<char>(lin), {});
  if (out.rc != 0) return out;
  std::ifstream in(json);
  const nlohmann::json trials = nlohmann::json::parse(in);
  checkout::ledger::Ledger l(ledger);
  for (const auto& ev : l.events(trials.at(0).at("checkout_id").get<std::string>(), 0, 100000))
    out.event_types.push_back(ev.type);
  return out;
}

// --runner-config is read as checkoutd reads its config's "runner" section: a
// setting over the defaults reaches the runner (the hold from the weight, off by
// default, announces itself with item.grip), and a bad field is refused with the
// server's own message naming it.
TEST(CheckoutExperiment, TheRunnerConfigIsMergedOverTheDefaultsAsTheServersIs) {
  const fs::path dir = fs::temp_directory_path() /
                       ("checkout_experiment_runner_config-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto grips = [](const SimRun& r) {
    return std::count(r.event_types.begin(), r.event_types.end(), "item.grip");
  };
  const SimRun plain = run_one(dir, "plain", "");
  ASSERT_EQ(plain.rc, 0) << plain.log;
  ASSERT_FALSE(plain.event_types.empty());
  EXPECT_EQ(grips(plain), 0) << "the hold from the weight is off by default";
  const SimRun hold = run_one(dir, "hold", "--runner-config '{\"signals\":{\"hold_safety\":2}}'");
  ASSERT_EQ(hold.rc, 0) << hold.log;
  EXPECT_GE(grips(hold), 1) << hold.log;
  const SimRun typo = run_one(dir, "typo", "--runner-config '{\"signals\":{\"hold_safty\":2}}'");
  EXPECT_NE(typo.rc, 0);
  EXPECT_NE(typo.log.find("--runner-config: runner.signals: hold_safty: unknown field"),
            std::string::npos)
      << typo.log;
  const SimRun bounds = run_one(dir, "bounds", "--runner-config '{\"max_regrasps\":-1}'");
  EXPECT_NE(bounds.rc, 0);
  EXPECT_NE(bounds.log.find("--runner-config: runner.max_regrasps: must be between 0 and 100"),
            std::string::npos)
      << bounds.log;
  const SimRun bad = run_one(dir, "bad", "--runner-config '[1'");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.log.find("--runner-config is not JSON"), std::string::npos) << bad.log;
  fs::remove_all(dir);
}

}  // namespace
