// The planner tools' own PNG/TIFF reading and PNG writing, checked against
// OpenCV's imgcodecs (which the tools no longer load) in both directions.
#include "image_files.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "frame_io.h"

namespace checkout::grasp_klingbeil {
namespace {

namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "grasp_klingbeil_image_files_test";
  fs::create_directories(dir);
  return dir / name;
}

std::string error_of(const fs::path& path) {
  try {
    read_gray_image(path.string());
  } catch (const FrameError& e) {
    return e.what();
  }
  return "read";
}

TEST(GraspKlingbeilImageFiles, ReadsWhatOpenCvWrites) {
  cv::Mat mm(37, 53, CV_16U), m(37, 53, CV_32F);
  for (int v = 0; v < mm.rows; ++v)
    for (int u = 0; u < mm.cols; ++u) {
      mm.at<uint16_t>(v, u) = static_cast<uint16_t>(300 + 977 * v + 13 * u);  // > 8 bits
      m.at<float>(v, u) = 0.25f + 0.001f * v + 1e-5f * u;
    }
  ASSERT_TRUE(cv::imwrite(temp("mm.png").string(), mm));
  ASSERT_TRUE(cv::imwrite(temp("mm.tif").string(), mm));
  ASSERT_TRUE(cv::imwrite(temp("m.tiff").string(), m));
  for (const char* name : {"mm.png", "mm.tif"}) {
    const GrayImage g = read_gray_image(temp(name).string());
    ASSERT_EQ(g.width, 53) << name;
    ASSERT_EQ(g.height, 37) << name;
    ASSERT_FALSE(g.is_float) << name;
    for (int v = 0; v < mm.rows; ++v)
      for (int u = 0; u < mm.cols; ++u)
        ASSERT_EQ(g.u16[v * 53 + u], mm.at<uint16_t>(v, u)) << name << " " << u << "," << v;
  }
  const GrayImage f = read_gray_image(temp("m.tiff").string());
  ASSERT_TRUE(f.is_float);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) ASSERT_EQ(f.f32[v * 53 + u], m.at<float>(v, u));
}

TEST(GraspKlingbeilImageFiles, OpenCvReadsTheOverlayPng) {
  const int w = 31, h = 17;
  std::vector<uint8_t> rgb(3 * w * h);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 7);
  write_rgb_png(temp("out.png").string(), w, h, rgb.data());
  const cv::Mat back = cv::imread(temp("out.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(back.cols, w);
  ASSERT_EQ(back.rows, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(back.at<cv::Vec3b>(v, u)[2 - c], rgb[3 * (v * w + u) + c]);  // BGR
  EXPECT_THROW(write_rgb_png((temp("no_such_dir") / "x.png").string(), w, h, rgb.data()),
               FrameError);
}

TEST(GraspKlingbeilImageFiles, BadFilesAreNamed) {
  cv::Mat rgb(20, 20, CV_8UC3, cv::Scalar(1, 2, 3)), gray8(20, 20, CV_8U, cv::Scalar(9));
  ASSERT_TRUE(cv::imwrite(temp("rgb.png").string(), rgb));
  ASSERT_TRUE(cv::imwrite(temp("gray8.png").string(), gray8));
  ASSERT_TRUE(cv::imwrite(temp("gray8.tif").string(), gray8));
  EXPECT_EQ(error_of(temp("rgb.png")),
            temp("rgb.png").string() + ": depth image must have one channel");
  EXPECT_EQ(error_of(temp("gray8.png")),
            temp("gray8.png").string() + ": depth image must be 16-bit (mm) or 32-bit float (m)");
  EXPECT_EQ(error_of(temp("gray8.tif")),
            temp("gray8.tif").string() + ": depth image must be 16-bit (mm) or 32-bit float (m)");
  std::ofstream(temp("junk.png")) << "not an image at all";
  EXPECT_EQ(error_of(temp("junk.png")),
            temp("junk.png").string() + ": cannot read image (not a PNG)");
  // A PNG cut short: the header is fine, the data are not.
  {
    cv::Mat mm(64, 64, CV_16U, cv::Scalar(1000));
    ASSERT_TRUE(cv::imwrite(temp("whole.png").string(), mm));
    std::ifstream whole(temp("whole.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(whole)), {});
    std::ofstream(temp("cut.png"), std::ios::binary) << bytes.substr(0, 60);
  }
  EXPECT_EQ(error_of(temp("cut.png")).rfind(temp("cut.png").string() + ": not a readable PNG", 0),
            0u)
      << error_of(temp("cut.png"));
  std::ofstream(temp("junk.tif")) << "not an image at all";
  EXPECT_EQ(error_of(temp("junk.tif")).rfind(temp("junk.tif").string() + ": cannot read image", 0),
            0u);
  EXPECT_EQ(error_of(temp("missing.png")), temp("missing.png").string() + ": cannot read image");
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
