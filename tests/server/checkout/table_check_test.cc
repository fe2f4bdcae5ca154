#include "checkout/table_check.h"

#include <gtest/gtest.h>

#include "server/checkout/table_frames.h"

#include <cmath>
#include <random>
#include <vector>

namespace checkout::runner {
namespace {

using Frame = testing::TableFrame;

TEST(TableCheck, AnEmptyTableWithNoiseIsClear) {
  const Frame fr([](double, double) { return 0.0; }, 0.002, 1);
  const TableCheck t = check_table(fr.f, {});
  EXPECT_TRUE(t.pose_known);
  EXPECT_TRUE(t.clear);
  EXPECT_EQ(t.blobs, 0);
}

TEST(TableCheck, ATenMillimetreItemIsNotClear) {
  // A 20 x 20 mm tile 10 mm high at (0.6, 0.05): 10 x 10 pixels.
  const Frame fr(
      [](double x, double y) {
        return std::abs(x - 0.6) < 0.01 && std::abs(y - 0.05) < 0.01 ? 0.010 : 0.0;
      },
      0.002, 2);
  const TableCheck t = check_table(fr.f, {});
  EXPECT_FALSE(t.clear);
  EXPECT_EQ(t.blobs, 1);
  EXPECT_NEAR(t.max_height_m, 0.010, 0.006);
}

TEST(TableCheck, SpecklesSmallerThanTheBlobSizeAreNoise) {
  // Single raised pixels (flying pixels) every 10th pixel of every 10th row.
  Frame fr([](double, double) { return 0.0; }, 0.0, 3);
  for (int v = 0; v < Frame::kH; v += 10)
    for (int u = 0; u < Frame::kW; u += 10) fr.xyz[(v * Frame::kW + u) * 3 + 2] -= 0.03f;
  EXPECT_TRUE(check_table(fr.f, {}).clear);
  TableCheckConfig one_px;
  one_px.min_blob_px = 1;
  EXPECT_FALSE(check_table(fr.f, one_px).clear);
}

TEST(TableCheck, ItemsOutsideTheWorkspaceDoNotCount) {
  const Frame fr([](double x, double) { return x > 0.7 ? 0.05 : 0.0; }, 0.0, 4);
  TableCheckConfig c;
  c.workspace_x = {0.30, 0.65};
  EXPECT_TRUE(check_table(fr.f, c).clear);
  c.workspace_x = {0.30, 0.95};
  EXPECT_FALSE(check_table(fr.f, c).clear);
}

TEST(TableCheck, AnUnknownCameraPoseSaysNothing) {
  Frame fr([](double, double) { return 0.05; }, 0.0, 5);
  fr.f.camera_pose = checkout_pose{};
  fr.f.camera_pose.orientation[0] = 1;
  const TableCheck t = check_table(fr.f, {});
  EXPECT_FALSE(t.pose_known);
  EXPECT_FALSE(t.clear);
}

TEST(TableCheck, ConfigFromJsonNamesWhatIsWrong) {
  TableCheckConfig c;
  apply_json({{"min_height_m", 0.01}, {"workspace_y", {-0.2, 0.2}}}, c);
  EXPECT_DOUBLE_EQ(c.min_height_m, 0.01);
  EXPECT_DOUBLE_EQ(c.workspace_y[1], 0.2);
  EXPECT_EQ(to_json(c)["min_blob_px"], 20);
  try {
    apply_json({{"workspace_x", {0.9, 0.3}}}, c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("workspace_x"), std::string::npos);
  }
  EXPECT_THROW(apply_json({{"min_hieght_m", 0.01}}, c), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::runner
