// The planner's own integral-image normals against PCL 1.13's
// IntegralImageNormalEstimation (AVERAGE_DEPTH_CHANGE, depth-dependent
// smoothing), which they replace: on rendered frames and on a DEV scene.
#include "surface_normals.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "frame_io.h"
#include "planning_image.h"
#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

// The normals as the planner computed them before (PCL, then turned to the camera).
std::vector<float> pcl_normals(const PlanningImage& img, const PlannerConfig& c) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(
      new pcl::PointCloud<pcl::PointXYZ>(img.width, img.height));
  const size_t n = static_cast<size_t>(img.width) * img.height;
  for (size_t i = 0; i < n; ++i)
    (*cloud)[i] = {img.xyz[3 * i], img.xyz[3 * i + 1], img.xyz[3 * i + 2]};
  cloud->is_dense = false;
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.AVERAGE_DEPTH_CHANGE);
  ne.setMaxDepthChangeFactor(static_cast<float>(c.normal_max_depth_change));
  ne.setNormalSmoothingSize(static_cast<float>(c.normal_smoothing_size));
  ne.setDepthDependentSmoothing(true);
  ne.setViewPoint(0.f, 0.f, 0.f);
  ne.setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  std::vector<float> out(3 * n, std::nanf(""));
  for (size_t i = 0; i < n; ++i) {
    float v[3] = {normals[i].normal_x, normals[i].normal_y, normals[i].normal_z};
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
    const float* p = &img.xyz[3 * i];
    if (v[0] * p[0] + v[1] * p[1] + v[2] * p[2] > 0)
      for (float& x : v) x = -x;
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len < 1e-6f) continue;
    for (int a = 0; a < 3; ++a) out[3 * i + a] = v[a] / len;
  }
  return out;
}

// Same pixels with a normal, and the same normals there.
void expect_same(const PlanningImage& img, const PlannerConfig& c, const std::string& what) {
  const std::vector<float> ours = estimate_normals(img, c);
  const std::vector<float> theirs = pcl_normals(img, c);
  ASSERT_EQ(ours.size(), theirs.size());
  size_t with = 0, differ = 0;
  double worst = 0;
  for (size_t i = 0; i < ours.size(); i += 3) {
    const bool a = !std::isnan(ours[i]), b = !std::isnan(theirs[i]);
    if (a != b) {
      ++differ;
      continue;
    }
    if (!a) continue;
    ++with;
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(double(ours[i + k]) - theirs[i + k]));
  }
  EXPECT_EQ(differ, 0u) << what;
  EXPECT_EQ(worst, 0.0) << what;  // bit for bit
  EXPECT_GT(with, ours.size() / 3 / 4) << what << ": too few normals to compare";
}

TEST(SurfaceNormals, MatchPclOnRenderedFrames) {
  const PlannerConfig c;
  for (double tilt : {0.0, 30.0, 47.0}) {
    const testing::SyntheticFrame f =
        testing::render(0.9, tilt, testing::SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
    PlanningImage img = make_planning_image(f.xyz.data(), f.width, f.height, f.intrinsics, c);
    densify(img, c);
    expect_same(img, c, "tilt " + std::to_string(tilt));
  }
}

TEST(SurfaceNormals, MatchPclOnADevScene) {
  const std::filesystem::path path =
      std::filesystem::path(CHECKOUT_SOURCE_DIR) / "../shared/data/scenes/mosd_learn36.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const LoadedFrame f = load_frame(path.string(), std::nullopt);
  for (double smoothing : {6.0, 10.0}) {
    PlannerConfig c;
    c.normal_smoothing_size = smoothing;
    PlanningImage img = make_planning_image(f.xyz.data(), f.width, f.height, f.intrinsics, c);
    densify(img, c);
    expect_same(img, c, "smoothing " + std::to_string(smoothing));
  }
}

// The planner asks only for the normals it reads, on both of its threads: the
// pixels asked for get the same normals bit for bit, the others none.
TEST(SurfaceNormals, SkippedPixelsHaveNoneAndTheRestAreTheSameOnTwoThreads) {
  const PlannerConfig c;
  const testing::SyntheticFrame f =
      testing::render(0.9, 30.0, testing::SceneBox{{0, 0, 0.10}, {0.07, 0.05}}, std::nullopt);
  PlanningImage img = make_planning_image(f.xyz.data(), f.width, f.height, f.intrinsics, c);
  densify(img, c);
  const std::vector<float> all = estimate_normals(img, c);
  std::vector<uint8_t> skip(static_cast<size_t>(img.width) * img.height, 0);
  for (size_t i = 0; i < skip.size(); ++i) skip[i] = (i / img.width + i % 7) % 3 == 0;
  WorkSharing sharing;
  const std::vector<float> some = estimate_normals(img, c, &skip, &sharing, 2);
  ASSERT_EQ(some.size(), all.size());
  size_t kept = 0;
  for (size_t i = 0; i < skip.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const float want = skip[i] ? std::nanf("") : all[3 * i + a];
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(some[3 * i + a])) << "pixel " << i;
      } else {
        EXPECT_EQ(some[3 * i + a], want) << "pixel " << i;
        kept += a == 0;
      }
    }
  EXPECT_GT(kept, skip.size() / 4) << "too few normals to compare";
}

TEST(SurfaceNormals, TinyImageHasNone) {
  PlanningImage img;
  img.width = img.height = 8;
  img.xyz.assign(3 * 64, 1.f);
  const std::vector<float> n = estimate_normals(img, PlannerConfig{});
  for (float x : n) EXPECT_TRUE(std::isnan(x));
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
