#ifndef CHECKOUT_BARCODE_RETAIL_ENHANCE_H_
#define CHECKOUT_BARCODE_RETAIL_ENHANCE_H_

#include <opencv2/core.hpp>

namespace checkout::barcode_retail {

/// Pixel filters of the enhancement round. Each one turns the same pixels into
/// a different decoder input, so a read in one filtered view and a read in
/// another are two looks, not one.
enum class Filter {
  kNone,
  kUnsharp,        ///< against defocus: unsharp_mask(sigma 1 photo px, amount 1.5)
  kLocalContrast,  ///< against uneven light and low contrast: equalise_local_contrast()
  kDeblur,         ///< against defocus: sampled from deconvolve_gaussian() of the photo, then
                   ///< equalise_local_contrast() (apply_filter() does the second half)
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

/// Richardson-Lucy deconvolution for a Gaussian point-spread function of
/// `sigma` px, `iterations` rounds from the blurred image itself. Unlike an
/// unsharp mask it restores narrow bars whose blurred peaks never reach the
/// threshold, without ringing into the quiet zone (the estimate stays positive).
/// @pre m is CV_8UC1 and non-empty, sigma > 0, iterations >= 1.
cv::Mat deconvolve_gaussian(const cv::Mat& m, double sigma, int iterations);

/// `m` through `f` (a shallow copy for kNone). `scale` is the view's pixels per
/// photo pixel: blur sizes are meant in photo pixels, the defocus being a
/// property of the photo, not of how finely a view resamples it. For kDeblur
/// only the contrast step: deconvolution belongs before resampling, at photo
/// resolution (see kDeblurSigma).
/// @pre m is CV_8UC1 and non-empty, scale > 0.
cv::Mat apply_filter(Filter f, const cv::Mat& m, double scale);

/// Point-spread sigma (photo px) and rounds for kDeblur. On the DEV photos
/// larger kernels read less (sigma 1.5: 195 instead of 196 at 0 deg, 177
/// instead of 180 with an extra 1 px blur), and more rounds read nothing more.
constexpr double kDeblurSigma = 1.0;
constexpr int kDeblurIterations = 10;

/// Short name for view names and reports: "", "sharp", "contrast", "deblur".
const char* filter_name(Filter f);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_ENHANCE_H_
