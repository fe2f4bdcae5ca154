#include "enhance.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace checkout::barcode_retail {

cv::Mat unsharp_mask(const cv::Mat& m, double sigma, double amount) {
  cv::Mat blurred, out;
  cv::GaussianBlur(m, blurred, {0, 0}, sigma);
  cv::addWeighted(m, 1.0 + amount, blurred, -amount, 0, out);
  return out;
}

cv::Mat equalise_local_contrast(const cv::Mat& m) {
  cv::Mat out;
  cv::createCLAHE(2.0, cv::Size(8, 8))->apply(m, out);
  return out;
}

cv::Mat deconvolve_gaussian(const cv::Mat& m, double sigma, int iterations) {
  // Offset keeps the ratio finite on black pixels.
  cv::Mat observed;
  m.convertTo(observed, CV_32F, 1.0 / 255.0, 0.01);
  // Every step in place into buffers made once: a fresh Mat for max() and
  // mul() in each iteration cost page faults; the same OpenCV calls, the same
  // numbers.
  cv::Mat estimate = observed.clone(), reblurred, ratio, correction;
  for (int i = 0; i < iterations; ++i) {
    cv::GaussianBlur(estimate, reblurred, {0, 0}, sigma);
    cv::max(reblurred, 1e-4, reblurred);
    cv::divide(observed, reblurred, ratio);
    cv::GaussianBlur(ratio, correction, {0, 0}, sigma);  // the Gaussian is its own mirror
    cv::multiply(estimate, correction, estimate);
  }
  cv::Mat out;
  estimate.convertTo(out, CV_8U, 255.0, -0.01 * 255.0);
  return out;
}

cv::Mat apply_filter(Filter f, const cv::Mat& m, double scale) {
  switch (f) {
    case Filter::kUnsharp:
      return unsharp_mask(m, std::max(1.0, scale), 1.5);
    case Filter::kLocalContrast:
    case Filter::kDeblur:
      return equalise_local_contrast(m);
    case Filter::kNone:
      break;
  }
  return m;
}

const char* filter_name(Filter f) {
  switch (f) {
    case Filter::kUnsharp:
      return "sharp";
    case Filter::kLocalContrast:
      return "contrast";
    case Filter::kDeblur:
      return "deblur";
    case Filter::kNone:
      break;
  }
  return "";
}

}  // namespace checkout::barcode_retail
