#include "localise.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

double angle_gap(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

// A 150 x 80 px field of random bars (1-4 px) centred at `centre`, its scan
// direction at `deg`, on a mid-grey noisy canvas.
cv::Mat frame_with_bars(cv::Point2f centre, double deg) {
  cv::Mat bars(80, 150, CV_8UC1, cv::Scalar(235));
  cv::RNG rng(11);
  for (int x = 0; x < bars.cols;) {
    const int w = rng.uniform(1, 5);
    if (rng.uniform(0, 2)) bars(cv::Rect(x, 0, std::min(w, bars.cols - x), bars.rows)).setTo(20);
    x += w;
  }
  cv::Mat canvas(480, 640, CV_8UC1);
  rng.fill(canvas, cv::RNG::NORMAL, 120, 12);
  cv::Mat r = cv::getRotationMatrix2D({bars.cols / 2.0f, bars.rows / 2.0f}, -deg, 1.0);
  r.at<double>(0, 2) += centre.x - bars.cols / 2.0;
  r.at<double>(1, 2) += centre.y - bars.rows / 2.0;
  cv::Mat mask(bars.size(), CV_8UC1, cv::Scalar(255)), warped, warped_mask;
  cv::warpAffine(bars, warped, r, canvas.size());
  cv::warpAffine(mask, warped_mask, r, canvas.size());
  warped.copyTo(canvas, warped_mask);
  return canvas;
}

TEST(BarcodeRetailLocalise, FindsRotatedBars) {
  const cv::Mat frame = frame_with_bars({320, 240}, 20);
  const auto found = localise_barcodes(frame);
  ASSERT_FALSE(found.empty());
  EXPECT_LT(cv::norm(found[0].box.center - cv::Point2f(320, 240)), 15);
  EXPECT_LT(angle_gap(found[0].box.angle, 20), 5);
}

TEST(BarcodeRetailLocalise, WithinALargeRegionFindsTheSymbol) {
  // A region far larger than the symbol, as when the frame-wide pass merges a
  // label with the text around it.
  const cv::Point2f centre(300, 250);
  const cv::Mat frame = frame_with_bars(centre, 20);
  Candidate parent;
  parent.box = cv::RotatedRect({330, 230}, cv::Size2f(420, 320), 20);
  const auto inner = localise_within(frame, parent);
  ASSERT_FALSE(inner.empty());
  const cv::RotatedRect& b = inner.front().box;
  EXPECT_LT(cv::norm(b.center - centre), 15);
  EXPECT_LT(angle_gap(b.angle, 20), 5);
  EXPECT_GT(b.size.width, 0.7 * 150);
  EXPECT_LT(b.size.width, 1.4 * 150);
  EXPECT_LT(b.size.area(), 0.5 * parent.box.size.area());
}

TEST(BarcodeRetailLocalise, CountsTheEdgesOfBarsAtAnyAngle) {
  const cv::Mat frame = frame_with_bars({320, 240}, 20);
  const std::vector<Candidate> found = localise_barcodes(frame);
  ASSERT_FALSE(found.empty());
  // 150 px of 1-4 px random bars: dozens of edges.
  EXPECT_GE(count_bar_edges(frame, found.front().box), 30);
}

TEST(BarcodeRetailLocalise, AnObjectEdgeHasAFewBarEdgesOnly) {
  // A dark box side against a smooth grey gradient (a rendered view with no
  // label): one step along the scan, however coherent its gradient is.
  cv::Mat frame(480, 640, CV_8UC1);
  for (int y = 0; y < frame.rows; ++y) frame.row(y).setTo(90 + y / 8);
  frame(cv::Rect(300, 0, 200, 480)).setTo(30);
  const cv::RotatedRect across_the_edge({300, 240}, {160, 120}, 0);
  EXPECT_LE(count_bar_edges(frame, across_the_edge), 2);
  // The same box with a field of bars on it counts them.
  const cv::Mat bars = frame_with_bars({320, 240}, 0);
  EXPECT_GE(count_bar_edges(bars, cv::RotatedRect({320, 240}, {150, 60}, 0)), 30);
}

// A 1600 x 1200 backdrop like the simulator's wall: a vertical gradient of
// 0.1 x 255 over the frame with sensor noise (sigma 2.5 levels).
cv::Mat backdrop() {
  cv::Mat wall(1200, 1600, CV_32F), noise(1200, 1600, CV_32F);
  for (int v = 0; v < wall.rows; ++v) wall.row(v).setTo(255 * (0.30 + 0.10 * (1.0 - v / 1200.0)));
  cv::RNG(3).fill(noise, cv::RNG::NORMAL, 0, 2.5);
  cv::Mat out;
  cv::Mat(wall + noise).convertTo(out, CV_8U);
  return out;
}

TEST(BarcodeRetailLocalise, TexturedBoundsLeaveTheFlatBackdropOut) {
  cv::Mat frame = backdrop();
  EXPECT_TRUE(textured_bounds(frame).empty());
  // Bars (and so an item's edges) in [700, 900) x [500, 580): the bounds hold
  // them with the margin, and little else.
  const cv::Mat bars = frame_with_bars({320, 240}, 0)(cv::Rect(245, 200, 150, 80));
  bars.copyTo(frame(cv::Rect(700, 500, 150, 80)));
  const cv::Rect r = textured_bounds(frame, 12, 64);
  EXPECT_LE(r.x, 700 - 64);
  EXPECT_LE(r.y, 500 - 64);
  EXPECT_GE(r.br().x, 850 + 64);
  EXPECT_GE(r.br().y, 580 + 64);
  EXPECT_EQ(r.x % 8, 0);
  EXPECT_EQ(r.y % 8, 0);
  EXPECT_LT(r.area(), frame.total() / 10);
  // Texture everywhere (the noisy canvas of the other tests): the whole image.
  const cv::Mat busy = frame_with_bars({320, 240}, 20);
  EXPECT_EQ(textured_bounds(busy), cv::Rect(0, 0, busy.cols, busy.rows));
}

}  // namespace
}  // namespace checkout::barcode_retail
