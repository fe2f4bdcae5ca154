#include "checkout/push_plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "server/checkout/table_frames.h"

namespace checkout::runner {
namespace {

using testing::TableFrame;

// Two 6 x 4 cm boxes, 4 cm high, touching end to end along x at y = 0.10 (left of
// the workspace middle).
double two_boxes(double x, double y) {
  return std::abs(x - 0.60) < 0.06 && std::abs(y - 0.10) < 0.02 ? 0.04 : 0.0;
}

std::vector<TableBlob> blobs_of(const TableFrame& fr) {
  std::vector<TableBlob> blobs;
  check_table(fr.f, {}, &blobs);
  return blobs;
}

TEST(PushPlan, SweepsAnEndOfTheOutlineSidewaysTowardTheMiddle) {
  const TableFrame fr(two_boxes, 0.001, 1);
  const auto plan = plan_push(blobs_of(fr), {}, {}, 0);
  ASSERT_TRUE(plan);
  const checkout_push& p = plan->push;
  // Across the outline, toward y = 0: from its +y side.
  EXPECT_NEAR(p.direction[0], 0, 0.05);
  EXPECT_NEAR(p.direction[1], -1, 0.01);
  EXPECT_EQ(p.direction[2], 0);
  EXPECT_NEAR(std::hypot(p.direction[0], p.direction[1]), 1, 1e-9);
  EXPECT_NEAR(p.start[1], 0.12 + 0.03, 0.006);
  // A quarter of the 12 cm in from an end, low on the flank.
  EXPECT_NEAR(std::abs(p.start[0] - 0.60), 0.03, 0.006);
  EXPECT_NEAR(p.start[2], 0.02, 0.002);
  // Past the far side: 3 cm clearance + 4 cm width + 3 cm.
  EXPECT_NEAR(p.distance, 0.10, 0.006);
  // The next push takes the other end.
  const auto next = plan_push(blobs_of(fr), {}, {}, 1);
  ASSERT_TRUE(next);
  EXPECT_NEAR(next->push.start[0] - 0.60, -(p.start[0] - 0.60), 0.006);
  EXPECT_EQ(plan->why["end"], "far");
  EXPECT_EQ(next->why["end"], "near");
}

TEST(PushPlan, NothingToPushOnAClearTable) {
  const TableFrame fr([](double, double) { return 0.0; }, 0.001, 2);
  EXPECT_FALSE(plan_push(blobs_of(fr), {}, {}, 0));
}

TEST(PushPlan, ConfigRefusesWhatItDoesNotKnow) {
  PushConfig c;
  apply_json({{"max_pushes", 3}, {"clearance_m", 0.02}}, c);
  EXPECT_EQ(c.max_pushes, 3);
  EXPECT_EQ(to_json(c)["clearance_m"], 0.02);
  EXPECT_THROW(apply_json({{"max_push", 3}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"max_pushes", -1}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"overtravel_m", "far"}}, c), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::runner
