#include "partial.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <random>

namespace checkout::barcode_retail {
namespace {

// A 95-module bar pattern (random elements of 1-4 modules, like EAN's) at
// `m` px per module, with `quiet` modules of paper each side, bars upright.
cv::Mat bars(int m, int quiet, unsigned seed, int& x0, int& x1) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> w(1, 4);
  const int modules = 95;
  cv::Mat img(60, (modules + 2 * quiet) * m, CV_8UC1, cv::Scalar(220));
  x0 = quiet * m;
  int x = 0;
  bool dark = true;
  while (x < modules) {
    const int e = std::min(x == 0 || x >= modules - 3 ? 1 : w(rng), modules - x);
    if (dark) cv::rectangle(img, cv::Rect(x0 + x * m, 5, e * m, 50), cv::Scalar(30), cv::FILLED);
    x += e;
    dark = !dark;
  }
  // End on a bar, like every retail symbol.
  cv::rectangle(img, cv::Rect(x0 + (modules - 1) * m, 5, m, 50), cv::Scalar(30), cv::FILLED);
  x1 = x0 + modules * m;
  cv::GaussianBlur(img, img, {0, 0}, 0.6);
  return img;
}

TEST(BarcodeRetailPartial, AWholeSymbolWithQuietZonesIsNotPartial) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    int x0, x1;
    const cv::Mat img = bars(3, 10, seed, x0, x1);
    const Point c{0.5f * (x0 + x1), 30};
    const BarRun r = measure_bar_run(img, c, 0.0, x0 - c.u, x1 - c.u, 95);
    EXPECT_FALSE(r.partial) << "seed " << seed << " bars " << r.bars0 << ".." << r.bars1;
    EXPECT_GE(r.module_px, 3.0);  // the outline's module or the narrow elements' (larger)
  }
}

TEST(BarcodeRetailPartial, APartOfTheBarsReadAsAShorterSymbolIsPartial) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    int x0, x1;
    const cv::Mat img = bars(3, 10, seed, x0, x1);
    // A UPC-E's 51 modules decoded from the middle of the 95.
    const double s0 = x0 + 22 * 3, s1 = s0 + 51 * 3;
    const Point c{static_cast<float>(0.5 * (s0 + s1)), 30};
    const BarRun r = measure_bar_run(img, c, 0.0, s0 - c.u, s1 - c.u, 51);
    EXPECT_TRUE(r.partial) << "seed " << seed;
    EXPECT_LT(r.bars0, s0 - c.u - 10 * 3);
    EXPECT_GT(r.bars1, s1 - c.u + 10 * 3);
  }
}

TEST(BarcodeRetailPartial, WorksAlongATurnedScanLine) {
  int x0, x1;
  const cv::Mat flat = bars(4, 12, 3, x0, x1);
  cv::Mat img;
  const cv::Point2f centre(flat.cols / 2.0f, flat.rows / 2.0f);
  cv::Mat rot = cv::getRotationMatrix2D(centre, -30, 1.0);  // turn by +30 deg (image y down)
  rot.at<double>(0, 2) += 100, rot.at<double>(1, 2) += 150;
  cv::warpAffine(flat, img, rot, cv::Size(flat.cols + 200, flat.rows + 300), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar(220));
  const double t = 30 * CV_PI / 180;
  const cv::Point2f c(static_cast<float>(rot.at<double>(0, 0) * 0.5 * (x0 + x1) +
                                         rot.at<double>(0, 1) * 30 + rot.at<double>(0, 2)),
                      static_cast<float>(rot.at<double>(1, 0) * 0.5 * (x0 + x1) +
                                         rot.at<double>(1, 1) * 30 + rot.at<double>(1, 2)));
  const double half = 0.5 * (x1 - x0);
  EXPECT_FALSE(measure_bar_run(img, {c.x, c.y}, t, -half, half, 95).partial);
  EXPECT_TRUE(measure_bar_run(img, {c.x, c.y}, t, -0.3 * half, 0.5 * half, 34).partial);
}

TEST(BarcodeRetailPartial, BarsResumingBehindAFingerAreSeen) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    int x0, x1;
    cv::Mat img = bars(3, 30, seed, x0, x1);
    // A whole symbol with a wide quiet zone and a printed mark (2 strokes) in it.
    cv::rectangle(img, cv::Rect(x1 + 15 * 3, 20, 3, 20), cv::Scalar(60), cv::FILLED);
    cv::rectangle(img, cv::Rect(x1 + 18 * 3, 20, 3, 20), cv::Scalar(60), cv::FILLED);
    const Point c{0.5f * (x0 + x1), 30};
    EXPECT_FALSE(measure_bar_run(img, c, 0.0, x0 - c.u, x1 - c.u, 95).resumes) << "seed " << seed;
    // A finger-grey band 15 modules wide across modules 50-65; a read of the
    // first 50 modules ends at it.
    cv::rectangle(img, cv::Rect(x0 + 50 * 3, 0, 15 * 3, img.rows), cv::Scalar(150), cv::FILLED);
    const double s1 = x0 + 49 * 3;
    const Point d{static_cast<float>(0.5 * (x0 + s1)), 30};
    const BarRun r = measure_bar_run(img, d, 0.0, x0 - d.u, s1 - d.u, 50);
    EXPECT_FALSE(r.partial) << "seed " << seed;  // the gap ends the bars ...
    EXPECT_TRUE(r.resumes) << "seed " << seed;   // ... and they go on behind it
  }
}

TEST(BarcodeRetailPartial, ModulesPerSymbology) {
  EXPECT_EQ(symbol_modules("EAN-13", 13), 95);
  EXPECT_EQ(symbol_modules("UPC-E", 13), 51);
  EXPECT_EQ(symbol_modules("ITF", 6), 63);
  EXPECT_EQ(symbol_modules("Code128", 10), 0);
}

}  // namespace
}  // namespace checkout::barcode_retail
