#ifndef CHECKOUT_BARCODE_RETAIL_ENHANCE_H_
#define CHECKOUT_BARCODE_RETAIL_ENHANCE_H_

#include <opencv2/core.hpp>

namespace checkout::barcode_retail {

/// Pixel filters of the enhancement round. Each one turns the same pixels into
/// a different decoder input, so a read in one filtered view and a read in
/// another are two looks, not one.
enum class Filter {
  kNone,
  kUnsharp,        ///< against defocus: unsharp_mask(sigma 2 px, amount 1.5)
  kLocalContrast,  ///< against uneven light and low contrast: equalise_local_contrast()
};

/// The image plus `amount` x its high-pass (Gaussian, `sigma` px).
/// @pre m is CV_8UC1, sigma > 0.
cv::Mat unsharp_mask(const cv::Mat& m, double sigma, double amount);

/// Contrast-limited adaptive histogram equalisation on an 8 x 8 tile grid
/// (clip limit 2): bars under a shadow, a vignette or a glossy highlight get the
/// same black/white swing as the rest, which decoders' global or per-row
/// thresholds need.
/// @pre m is CV_8UC1 and non-empty.
cv::Mat equalise_local_contrast(const cv::Mat& m);

/// `m` through `f` (a shallow copy for kNone).
/// @pre m is CV_8UC1 and non-empty.
cv::Mat apply_filter(Filter f, const cv::Mat& m);

/// Short name for view names and reports: "", "sharp", "contrast".
const char* filter_name(Filter f);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_ENHANCE_H_
