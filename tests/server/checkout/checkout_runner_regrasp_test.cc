// The runner's regrasp of an item no view read (issue 11 item 1) against the
// scripted fake robot: what the grasp choice had to choose from goes on record.
#include <gtest/gtest.h>

#include "checkout/checkout_runner.h"
#include "server/checkout/runner_rig.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using Rig = testing::RunnerRig;

TEST(CheckoutRunnerRegrasp, TheChoiceOnAnUnreadItemRecordsItsOptions) {
  // The 5 cm grasp covers the label: one place-back, then a grasp across the
  // other pair. Only that second choice was on an unread item.
  Rig rig({{"signals", true},
           {"items", json::array({{{"gtin", "05012345678900"}, {"hidden_by_spread", {0.05}}}})}});
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  const auto planned = rig.events_of("grasp.planned");
  ASSERT_EQ(planned.size(), 2u);
  EXPECT_FALSE(planned[0].contains("options"));
  ASSERT_TRUE(planned[1].contains("options"));
  const json& options = planned[1]["options"];
  // fake_planner's five grasps, in the planner's order: the failed-free best
  // (along, 5 cm) first, the one across (4 cm) second, all on the one item's
  // patch, none failed before (a barcode not read is no failed grasp).
  ASSERT_EQ(options.size(), 5u);
  EXPECT_EQ(options[0]["face_pair"]["axis"], planned[0]["face_pair"]["axis"]);
  EXPECT_DOUBLE_EQ(options[1]["face_pair"]["width_m"].get<double>(), 0.04);
  EXPECT_TRUE(options[1]["near"].get<bool>());
  for (const json& o : options) {
    EXPECT_FALSE(o["tabu"].get<bool>());
    EXPECT_TRUE(o["face_pair"].contains("length_m"));
    EXPECT_TRUE(o["face_pair"].contains("end_share"));
  }
}

}  // namespace
}  // namespace checkout::runner
