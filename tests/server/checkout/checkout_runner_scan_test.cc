// The runner's cross-view barcode decision (scan_evidence.h) end to end: the
// scripted fake robot shows per wrist view what the fake reader reports.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

RunnerConfig scan_config() {
  RunnerConfig cfg;
  cfg.max_regrasps = 1;
  return cfg;
}

// The shared rig with the three catalogue products and one regrasp per item.
struct Rig : testing::RunnerRig {
  explicit Rig(const json& items) : RunnerRig(json{{"items", items}}, scan_config()) {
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

}  // namespace
}  // namespace checkout::runner
