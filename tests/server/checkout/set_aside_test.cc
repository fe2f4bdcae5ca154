#include "checkout/set_aside.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

namespace checkout::runner {
namespace {

using ::testing::HasSubstr;

TEST(SetAside, CoversGraspsWithinEachItemsRadius) {
  SetAside s;
  EXPECT_FALSE(s.covers(0.5, 0.0));
  s.add({0.5, 0.0, 0.06, "barcode_not_found", "no barcode read after 2 regrasps"});
  s.add({0.8, 0.2, 0.10, "slipped", "4 grasps failed on this item (last: slipped)"});
  EXPECT_TRUE(s.covers(0.5, 0.059));
  EXPECT_FALSE(s.covers(0.5, 0.061));
  EXPECT_TRUE(s.covers(0.8, 0.29));
  EXPECT_FALSE(s.covers(0.65, 0.1));
  EXPECT_EQ(s.size(), 2);
  s.clear();
  EXPECT_TRUE(s.empty());
}

TEST(SetAside, ARadiusMustBePositive) {
  SetAside s;
  EXPECT_THROW(s.add({0.5, 0.0, 0.0, "slipped", "why"}), std::invalid_argument);
}

TEST(SetAside, TheSummaryNamesEachItemsReasonAndPlace) {
  SetAside s;
  s.add({0.62, -0.14, 0.06, "barcode_not_found", "no barcode read after 2 regrasps"});
  EXPECT_EQ(s.summary(),
            "1 item set aside on the table for a person to scan: no barcode read after 2 regrasps "
            "(last grasped at x 0.62 m, y -0.14 m)");
  s.add({0.3, 0.2, 0.06, "slipped", "4 grasps failed on this item (last: slipped)"});
  EXPECT_THAT(s.summary(), HasSubstr("2 items set aside"));
  EXPECT_THAT(
      s.summary(),
      HasSubstr("; 4 grasps failed on this item (last: slipped) (last grasped at x 0.30 m"));
}

TEST(SetAside, ALongItemIsCoveredToItsFarEnd) {
  FacePair short_item;  // no long axis
  EXPECT_DOUBLE_EQ(set_aside_radius(short_item, 0.06), 0.06);
  FacePair tube;
  tube.length_m = 0.16;
  tube.end_share = 0.0;  // grasped in the middle: 8 cm to either end, 2 cm for the turn
  EXPECT_NEAR(set_aside_radius(tube, 0.06), 0.10, 1e-12);
  tube.end_share = 0.75;  // near one end: the far end 14 cm off
  EXPECT_NEAR(set_aside_radius(tube, 0.06), 0.16, 1e-12);
  FacePair small_box;
  small_box.length_m = 0.06;
  EXPECT_DOUBLE_EQ(set_aside_radius(small_box, 0.06), 0.06);
}

}  // namespace
}  // namespace checkout::runner
