// Regression tests for the configuration findings of the attack run (issue 13).

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "app/config.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::app {
namespace {

using ledger::testing::TempDir;
using ::testing::HasSubstr;

std::string error_of(std::vector<std::string> args) {
  args.insert(args.begin(), "checkoutd");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    parse_command_line(static_cast<int>(argv.size()), argv.data());
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a ConfigError: ") + e.what();
  }
  return "";
}

std::string write_config(const TempDir& dir, const nlohmann::json& j) {
  const auto file = dir / "c.json";
  std::ofstream(file) << j.dump();
  return file.string();
}

// Finding 12: the example config's placeholder secrets authenticated.
TEST(ConfigHardening, ExampleConfigPlaceholdersAreRefused) {
  const std::string e =
      error_of({"--config", std::string(CHECKOUT_SOURCE_DIR) + "/deploy/checkoutd.example.json"});
  EXPECT_THAT(e, HasSubstr("placeholder"));
  EXPECT_THAT(error_of({"--token", "pos-1:pos:changeme-changeme-changeme"}),
              HasSubstr("placeholder"));
}

// Finding 12: the example listens on loopback only; TLS goes in front.
TEST(ConfigHardening, ExampleConfigListensOnLoopback) {
  std::ifstream in(std::string(CHECKOUT_SOURCE_DIR) + "/deploy/checkoutd.example.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("listen").get<std::string>().rfind("127.0.0.1:", 0), 0u);
}

// Finding 16: --lanes 99999999999 aborted with std::out_of_range.
TEST(ConfigHardening, HugeLaneCountIsAConfigError) {
  EXPECT_THAT(error_of({"--lanes", "99999999999"}),
              HasSubstr("--lanes: expected a number from 1 to 16"));
}

// Finding 16: --check-config accepted a secret a real start refuses.
TEST(ConfigHardening, CheckConfigRefusesWhatAStartRefuses) {
  EXPECT_THAT(error_of({"--check-config", "--token", "pos-1:pos:short"}),
              HasSubstr("shorter than 16"));
  EXPECT_THAT(error_of({"--check-config", "--token", "a:pos:0123456789abcdef0", "--token",
                        "a:pos:0123456789abcdef1"}),
              HasSubstr("given twice"));
}

// Finding 16: a negative tabu_radius_m was accepted.
TEST(ConfigHardening, NegativeRadiiAreRefused) {
  TempDir dir;
  EXPECT_THAT(error_of({"--config", write_config(dir, {{"runner", {{"tabu_radius_m", -0.01}}}})}),
              HasSubstr("runner.tabu_radius_m: must be between"));
  EXPECT_THAT(error_of({"--config", write_config(dir, {{"runner", {{"same_item_radius_m", -1}}}})}),
              HasSubstr("runner.same_item_radius_m: must be between"));
}

// Finding 4: the cancel grace is configurable.
TEST(ConfigHardening, CancelGraceIsALimit) {
  TempDir dir;
  const std::string file = write_config(
      dir, {{"limits", {{"cancel_grace_ms", 750}, {"max_connections_per_client", 4}}}});
  std::vector<std::string> args{"checkoutd", "--config", file};
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  const Invocation inv = parse_command_line(static_cast<int>(argv.size()), argv.data());
  EXPECT_EQ(inv.config.cancel_grace.count(), 750);
  EXPECT_EQ(inv.config.limits.max_connections_per_client, 4u);
}

}  // namespace
}  // namespace checkout::app
