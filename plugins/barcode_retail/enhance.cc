#include "enhance.h"

#include <opencv2/imgproc.hpp>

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

cv::Mat apply_filter(Filter f, const cv::Mat& m) {
  switch (f) {
    case Filter::kUnsharp:
      return unsharp_mask(m, 2.0, 1.5);
    case Filter::kLocalContrast:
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
    case Filter::kNone:
      break;
  }
  return "";
}

}  // namespace checkout::barcode_retail
