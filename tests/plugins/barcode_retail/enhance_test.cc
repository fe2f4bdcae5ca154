#include "enhance.h"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

// Vertical bars (8 px period) whose grey levels are `dark`/`light`.
void paint_bars(cv::Mat& m, cv::Rect where, int dark, int light) {
  for (int x = where.x; x < where.x + where.width; ++x)
    m(cv::Rect(x, where.y, 1, where.height)).setTo(((x / 4) % 2) ? light : dark);
}

double swing(const cv::Mat& m, cv::Rect where) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(m(where), &lo, &hi);
  return hi - lo;
}

TEST(BarcodeRetailEnhance, LocalContrastLiftsBarsInShadow) {
  // A label half in shadow: the same bars at a swing of 12 grey levels on the
  // left and 160 on the right. Per-row or global thresholds see only the right.
  // Blur and noise as in a photo, so grey levels spread as they do there.
  cv::Mat m(128, 256, CV_8UC1, cv::Scalar(0));
  paint_bars(m, {0, 0, 128, 128}, 20, 32);
  paint_bars(m, {128, 0, 128, 128}, 60, 220);
  cv::GaussianBlur(m, m, {0, 0}, 1.0);
  cv::Mat noise(m.size(), CV_8UC1);
  cv::randn(noise, 0, 2);
  m += noise;
  const cv::Mat out = equalise_local_contrast(m);
  ASSERT_EQ(out.size(), m.size());
  ASSERT_EQ(out.type(), CV_8UC1);
  const cv::Rect shadow(16, 16, 96, 96);
  EXPECT_GT(swing(out, shadow), 1.5 * swing(m, shadow));  // clip limit 2 caps the gain near 2
  // Bars stay bars: dark stays darker than light (no inversion).
  EXPECT_LT(out.at<uchar>(64, 16), out.at<uchar>(64, 20));
}

TEST(BarcodeRetailEnhance, UnsharpMaskSteepensABlurredEdge) {
  cv::Mat step(32, 64, CV_8UC1, cv::Scalar(60));
  step(cv::Rect(32, 0, 32, 32)).setTo(200);
  cv::Mat blurred;
  cv::GaussianBlur(step, blurred, {0, 0}, 2.0);
  const cv::Mat sharp = unsharp_mask(blurred, 2.0, 1.5);
  // Steepest grey-level step along a row: 2.5 x G(2) - 1.5 x G(2.8) gives 1.44 x.
  auto steepest = [](const cv::Mat& im) {
    int best = 0;
    for (int x = 1; x < im.cols; ++x) best = std::max(best, im.at<uchar>(16, x) - im.at<uchar>(16, x - 1));
    return best;
  };
  EXPECT_GT(steepest(sharp), 1.3 * steepest(blurred));
  // Flat areas far from the edge are left alone.
  EXPECT_NEAR(sharp.at<uchar>(16, 4), 60, 1);
}

TEST(BarcodeRetailEnhance, ApplyFilterDispatches) {
  cv::Mat m(64, 64, CV_8UC1, cv::Scalar(0));
  paint_bars(m, {0, 0, 64, 64}, 40, 60);
  EXPECT_EQ(cv::norm(apply_filter(Filter::kNone, m, 1.0), m, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(apply_filter(Filter::kLocalContrast, m, 1.0), equalise_local_contrast(m), cv::NORM_INF), 0);
  // The deconvolution happens before resampling; the view gets the contrast step.
  EXPECT_EQ(cv::norm(apply_filter(Filter::kDeblur, m, 1.0), equalise_local_contrast(m), cv::NORM_INF), 0);
  EXPECT_STREQ(filter_name(Filter::kLocalContrast), "contrast");
  EXPECT_STREQ(filter_name(Filter::kDeblur), "deblur");
}

TEST(BarcodeRetailEnhance, UnsharpSigmaIsInPhotoPixels) {
  cv::Mat m(64, 64, CV_8UC1, cv::Scalar(0));
  paint_bars(m, {0, 0, 64, 64}, 40, 200);
  // A view sampled 3x finer than the photo gets a 3x wider kernel.
  EXPECT_EQ(cv::norm(apply_filter(Filter::kUnsharp, m, 3.0), unsharp_mask(m, 3.0, 1.5), cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(apply_filter(Filter::kUnsharp, m, 3.0), unsharp_mask(m, 1.0, 1.5), cv::NORM_INF), 0);
  // Never narrower than one view pixel.
  EXPECT_EQ(cv::norm(apply_filter(Filter::kUnsharp, m, 0.5), unsharp_mask(m, 1.0, 1.5), cv::NORM_INF), 0);
}

TEST(BarcodeRetailEnhance, DeconvolutionUndoesAGaussianBlur) {
  // Bars three pixels wide, blurred by the point-spread function it assumes:
  // the restored image is closer to the sharp one than the blurred image is.
  cv::Mat sharp(48, 96, CV_8UC1, cv::Scalar(230));
  for (int x = 12; x < 84; x += 6) sharp(cv::Rect(x, 0, 3, 48)).setTo(25);
  cv::Mat blurred;
  cv::GaussianBlur(sharp, blurred, {0, 0}, kDeblurSigma);
  const cv::Mat restored = deconvolve_gaussian(blurred, kDeblurSigma, kDeblurIterations);
  ASSERT_EQ(restored.size(), sharp.size());
  ASSERT_EQ(restored.type(), CV_8UC1);
  const cv::Rect inner(8, 8, 80, 32);
  EXPECT_LT(cv::norm(restored(inner), sharp(inner), cv::NORM_L2), 0.7 * cv::norm(blurred(inner), sharp(inner), cv::NORM_L2));
}

}  // namespace
}  // namespace checkout::barcode_retail
