#include "checkout/table_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace checkout::runner {
namespace {

// A synthetic frame of a camera 1 m above (0.6, 0, 0) looking straight down:
// optical x = -y, y = -x, z = -z of the base frame. `height(x, y)` is the scene.
struct Frame {
  template <class Height>
  Frame(Height height, double noise_m, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, noise_m);
    xyz.resize(kW * kH * 3);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        // Pixel ray through (u, v) at the table: 2 mm per pixel at 1 m.
        const double xc = (u - kW / 2) * 0.002, yc = (v - kH / 2) * 0.002;
        const double bx = 0.6 - yc, by = -xc;
        const double z = 1.0 - height(bx, by) + (noise_m > 0 ? n(rng) : 0);
        float* p = &xyz[(v * kW + u) * 3];
        p[0] = static_cast<float>(xc * z);
        p[1] = static_cast<float>(yc * z);
        p[2] = static_cast<float>(z);
      }
    f.width = kW;
    f.height = kH;
    f.xyz = xyz.data();
    f.intrinsics = {500, 500, kW / 2.0, kH / 2.0};
    f.camera_pose.position[0] = 0.6;
    f.camera_pose.position[2] = 1.0;
    f.camera_pose.orientation[1] = std::sqrt(0.5);
    f.camera_pose.orientation[2] = -std::sqrt(0.5);
  }
  static constexpr int kW = 160, kH = 120;
  std::vector<float> xyz;
  checkout_depth_frame f{};
};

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
