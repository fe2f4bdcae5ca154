// Reading depth files: 16-bit PNG (mm), float TIFF (m), PCD, and the one-line errors.
#include "frame_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "synthetic_frames.h"

namespace checkout::grasp_klingbeil {
namespace {

namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "grasp_klingbeil_frame_io_test";
  fs::create_directories(dir);
  return dir / name;
}

std::string error_of(const std::string& path, const std::optional<Intrinsics>& k) {
  try {
    load_frame(path, k);
  } catch (const FrameError& e) {
    return e.what();
  }
  return "loaded";
}

TEST(GraspKlingbeilFrameIo, DepthImagesInMillimetresAndMetres) {
  const testing::SyntheticFrame f = testing::render(0.9, 20.0, testing::SceneBox{{0, 0, 0.1}, {0.06, 0.16}}, {});
  cv::Mat mm(f.height, f.width, CV_16U), m(f.height, f.width, CV_32F);
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const float z = f.xyz[3 * (v * f.width + u) + 2];
      mm.at<uint16_t>(v, u) = std::isnan(z) ? 0 : static_cast<uint16_t>(std::lround(z * 1000));
      m.at<float>(v, u) = std::isnan(z) ? 0.f : z;
    }
  ASSERT_TRUE(cv::imwrite(temp("depth.png").string(), mm));
  ASSERT_TRUE(cv::imwrite(temp("depth.tif").string(), m));
  for (const char* name : {"depth.png", "depth.tif"}) {
    const LoadedFrame g = load_frame(temp(name).string(), f.intrinsics);
    ASSERT_EQ(g.width, 640);
    const size_t i = 3 * (240 * 640 + 320);
    EXPECT_NEAR(g.xyz[i + 2], f.xyz[i + 2], 0.0006) << name;
    EXPECT_NEAR(g.xyz[i], f.xyz[i], 0.0006) << name;
  }
  EXPECT_EQ(error_of(temp("depth.png").string(), std::nullopt),
            temp("depth.png").string() + ": a depth image needs --intrinsics fx,fy,cx,cy");
  cv::Mat blank(48, 64, CV_16U, cv::Scalar(0));
  ASSERT_TRUE(cv::imwrite(temp("blank.png").string(), blank));
  EXPECT_EQ(error_of(temp("blank.png").string(), f.intrinsics), temp("blank.png").string() + ": no valid depth");
  cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite(temp("rgb.png").string(), rgb));
  EXPECT_NE(error_of(temp("rgb.png").string(), f.intrinsics).find("one channel"), std::string::npos);
}

TEST(GraspKlingbeilFrameIo, PcdIsReadAndIntrinsicsAreFitted) {
  const testing::SyntheticFrame f = testing::render(0.9, 20.0, testing::SceneBox{{0, 0, 0.1}, {0.06, 0.16}}, {});
  pcl::PointCloud<pcl::PointXYZ> cloud(f.width, f.height);
  for (size_t i = 0; i < cloud.size(); ++i) cloud[i] = {f.xyz[3 * i], f.xyz[3 * i + 1], f.xyz[3 * i + 2]};
  cloud.is_dense = false;
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(temp("scene.pcd").string(), cloud), 0);
  const LoadedFrame g = load_frame(temp("scene.pcd").string(), std::nullopt);
  EXPECT_TRUE(g.intrinsics_fitted);
  EXPECT_NEAR(g.intrinsics.fx, 525, 0.01);
  EXPECT_NEAR(g.intrinsics.cy, 239.5, 0.01);

  pcl::PointCloud<pcl::PointXYZ> flat;
  for (int i = 0; i < 500; ++i) flat.push_back({0.001f * i, 0.f, 1.f});
  ASSERT_EQ(pcl::io::savePCDFileBinary(temp("flat.pcd").string(), flat), 0);
  EXPECT_EQ(error_of(temp("flat.pcd").string(), std::nullopt),
            temp("flat.pcd").string() + ": point cloud is not organized (height 1)");
  EXPECT_EQ(error_of(temp("missing.pcd").string(), std::nullopt), temp("missing.pcd").string() + ": no such file");
}

// tests/fuzz/frame_io_fuzz: PCL 1.13 crashed (null read) on an unknown header
// line and on a header without its size fields, and threw std::length_error on
// absurd sizes. The planner's own PCD reader must name the file and the fault
// in each case (an unknown line it may skip, as the PCD format allows comments).
TEST(GraspKlingbeilFrameIo, MalformedPcdHeadersAreNamedErrors) {
  pcl::PointCloud<pcl::PointXYZ> cloud(16, 16);
  for (size_t i = 0; i < cloud.size(); ++i) cloud[i] = {0.01f * (i % 16), 0.01f * (i / 16), 0.6f};
  ASSERT_EQ(pcl::io::savePCDFileASCII(temp("plane.pcd").string(), cloud), 0);
  std::ifstream in(temp("plane.pcd"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("VERSION"), 7, "VE\x12SION");
  std::ofstream(temp("unknown-field.pcd")) << text;
  EXPECT_EQ(error_of(temp("unknown-field.pcd").string(), std::nullopt), "loaded");
  const std::string unknown = text;
  text = "# .PCD v0.7\nPOINTS 256\n" + text.substr(text.find("DATA"));
  std::ofstream(temp("no-fields.pcd")) << text;
  EXPECT_EQ(error_of(temp("no-fields.pcd").string(), std::nullopt),
            temp("no-fields.pcd").string() + ": not a PCD file (no FIELDS, WIDTH, HEIGHT or DATA)");
  // A header whose sizes made PCL throw std::length_error (the fuzz input, less its
  // two selector bytes).
  std::ifstream fuzzed("tests/fuzz/regressions/frame_io_fuzz/pcd-header-length-error", std::ios::binary);
  ASSERT_TRUE(fuzzed);
  std::ofstream(temp("length-error.pcd"), std::ios::binary)
      << std::string((std::istreambuf_iterator<char>(fuzzed)), {}).substr(2);
  const std::string length_error = error_of(temp("length-error.pcd").string(), std::nullopt);
  EXPECT_NE(length_error, "loaded");
  EXPECT_EQ(length_error.rfind(temp("length-error.pcd").string() + ": ", 0), 0u) << length_error;
  text = unknown;
  text.erase(text.find("DATA"));
  std::ofstream(temp("no-data.pcd")) << text;
  EXPECT_EQ(error_of(temp("no-data.pcd").string(), std::nullopt),
            temp("no-data.pcd").string() + ": not a PCD file (no FIELDS, WIDTH, HEIGHT or DATA)");
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
