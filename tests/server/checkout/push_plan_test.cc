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

// A 8 x 4 cm box, 4 cm high, at x 0.44-0.52: the frame (x 0.48-0.72) sees its far
// half, cut by the frame's bottom rows (work seed 2, cluttered #4: a soda bottle
// rolled to the table's near strip, 3 x 2 cm of it in view, no grasp on it).
double box_cut_by_the_border(double x, double y) {
  return std::abs(x - 0.48) < 0.04 && std::abs(y - 0.05) < 0.02 ? 0.04 : 0.0;
}

TEST(PushPlan, AnOutlineTheFrameCutsIsPushedIntoViewFromBeyondTheBorder) {
  const TableFrame fr(box_cut_by_the_border, 0.001, 3);
  TableCheckConfig table;
  table.workspace_x = {0.40, 1.00};
  const auto blobs = blobs_of(fr);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_GE(blobs[0].cut_points.size(), 3u);
  for (int attempt : {0, 1}) {
    const auto plan = plan_push(blobs, table, {}, attempt);
    ASSERT_TRUE(plan);
    const checkout_push& p = plan->push;
    // Straight away from the cut (+x), from the workspace's edge behind it.
    EXPECT_NEAR(p.direction[0], 1, 0.01);
    EXPECT_NEAR(p.direction[1], 0, 0.1);
    EXPECT_NEAR(p.start[0], 0.40, 0.004);
    EXPECT_NEAR(p.start[1], 0.05, 0.004);
    EXPECT_NEAR(p.start[2], 0.02, 0.002);
    // Past the seen part's far side (x 0.52) by the overtravel.
    EXPECT_NEAR(p.start[0] + p.distance * p.direction[0], 0.52 + 0.03, 0.006);
    EXPECT_EQ(plan->why["end"], "into_view");
  }
  // At most into_view_reach_m beyond the border.
  PushConfig shorter;
  shorter.into_view_reach_m = 0.05;
  const auto near = plan_push(blobs, table, shorter, 0);
  ASSERT_TRUE(near);
  // The cut points are on the box's top, 4 cm nearer the camera: x 0.487.
  EXPECT_NEAR(near->push.start[0], 0.487 - 0.05, 0.004);
}

TEST(PushPlan, NoRoomBeyondTheBorderFallsBackToTheSidewaysSweep) {
  const TableFrame fr(box_cut_by_the_border, 0.001, 4);
  TableCheckConfig table;
  table.workspace_x = {0.47, 1.00};  // 1 cm beyond the border: no room for the fingertips
  const auto plan = plan_push(blobs_of(fr), table, {}, 0);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->why["end"], "far");
}

// The two boxes at y = 0.05, and a 10 cm tall one beside their far end.
TableFrame two_boxes_and_a_tall_one() {
  return TableFrame(
      [](double x, double y) {
        if (std::abs(x - 0.63) < 0.02 && y > 0.09 && y < 0.12) return 0.10;
        return two_boxes(x, y + 0.05);
      },
      0.001, 5);
}

TEST(PushPlan, TheHandComesDownWhereTheFrameShowsNothingUnderIt) {
  // The two boxes at y = 0.05, and a 10 cm tall one beside their far end, where
  // the push would start: the palm (124 mm along the push) would come down on it
  // at 3, 5 and 7 cm out. The push takes the near end.
  const TableFrame fr = two_boxes_and_a_tall_one();
  const auto blobs = blobs_of(fr);
  ASSERT_EQ(blobs.size(), 2u);
  const auto plan = plan_push(blobs, {}, {}, 0);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->why["end"], "near") << plan->why.dump();
  EXPECT_EQ(plan->why["clear_way_down"], true);
  EXPECT_NEAR(plan->push.start[0], 0.57, 0.006);
  EXPECT_NEAR(plan->push.start[1], 0.10, 0.006);
  // Without the tall box, the far end, as the attempt asks.
  const TableFrame open([](double x, double y) { return two_boxes(x, y + 0.05); }, 0.001, 5);
  const auto free = plan_push(blobs_of(open), {}, {}, 0);
  ASSERT_TRUE(free);
  EXPECT_EQ(free->why["end"], "far");
  EXPECT_NEAR(free->push.start[0], 0.63, 0.006);
}

TEST(PushPlan, ATargetOutlineIsPushedWithTheWayDownCheckedAgainstEveryOutline) {
  // The scene of the test above; the push aims at the two boxes by name (as for a
  // grasp the planner saw colliding), and the tall box still keeps the hand off
  // the far end.
  const TableFrame fr = two_boxes_and_a_tall_one();
  const auto blobs = blobs_of(fr);
  ASSERT_EQ(blobs.size(), 2u);
  const TableBlob* boxes = blobs[0].points.size() > blobs[1].points.size() ? &blobs[0] : &blobs[1];
  const auto plan = plan_push(blobs, {}, {}, 0, boxes);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->why["end"], "near");
  EXPECT_NEAR(plan->push.start[0], 0.57, 0.006);
  // Aimed at the tall box instead: its own outline is swept.
  const TableBlob* tall = boxes == &blobs[0] ? &blobs[1] : &blobs[0];
  const auto other = plan_push(blobs, {}, {}, 0, tall);
  ASSERT_TRUE(other);
  EXPECT_LT(other->why["outline"]["px"].get<size_t>(), boxes->points.size());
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
  EXPECT_THROW(apply_json({{"into_view_reach_m", 0.5}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"max_pushes", -1}}, c), std::invalid_argument);
  EXPECT_THROW(apply_json({{"overtravel_m", "far"}}, c), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::runner
