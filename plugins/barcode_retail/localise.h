#ifndef CHECKOUT_BARCODE_RETAIL_LOCALISE_H_
#define CHECKOUT_BARCODE_RETAIL_LOCALISE_H_

#include <opencv2/core.hpp>

#include <vector>

namespace checkout::barcode_retail {

/// A region that looks like a linear barcode.
struct Candidate {
  /// Region in full-image pixels; angle (deg) is the scan direction, i.e. the
  /// dominant gradient direction across the bars; width runs along it.
  cv::RotatedRect box;
  double coherence = 0;  ///< mean orientation coherence in [0, 1]
  double score = 0;      ///< ranking: area x coherence
};

/// Settings of the localiser (defaults chosen on the DEV photos; see README).
struct LocaliserOptions {
  int work_size = 640;           ///< longest side of the analysis image, px
  double min_coherence = 0.55;   ///< structure-tensor coherence of bar texture
  double min_energy_frac = 0.1;  ///< gradient energy vs the 99th percentile
  int max_candidates = 3;
  /// localise_within(): energy threshold inside a region already found bar-like;
  /// only the densest bar texture, the symbol itself, stays above it.
  double inner_energy_frac = 0.5;
};

/// Finds barcode-like regions and their orientation from the gradient structure
/// tensor: parallel bars give strong, coherent gradients in one direction.
/// Works at any in-plane angle. Returns at most max_candidates, best first.
/// @pre gray is CV_8UC1 and non-empty.
std::vector<Candidate> localise_barcodes(const cv::Mat& gray, const LocaliserOptions& options = {});

/// Localisation again inside `parent`, on an upright crop of it sampled at
/// about `options.work_size` px: a small symbol that the frame-wide pass merged
/// with nearby text or edges into one large region comes out as a region of its
/// own (the energy threshold is options.inner_energy_frac). Returns the regions
/// found there that cover at most half of the parent, mapped back to `gray`.
/// @pre gray is CV_8UC1 and non-empty.
std::vector<Candidate> localise_within(const cv::Mat& gray, const Candidate& parent, const LocaliserOptions& options = {});

/// The most bar edges along any of a few scan lines through `box`, at photo
/// resolution: intensity swings of more than `min_swing` grey levels (with
/// hysteresis, so noise on a flat surface counts nothing). The smallest linear
/// symbol has 30-odd edges; a region made of one or two object edges, which
/// the localiser also finds coherent, has a handful.
/// @pre gray is CV_8UC1 and non-empty.
int count_bar_edges(const cv::Mat& gray, const cv::RotatedRect& box, int min_swing = 8);

/// An upright crop of `gray` around `box`, rotated so that the scan direction is
/// horizontal, widened by quiet-zone margins and scaled so decoders get enough
/// pixels (at least `min_rows` rows, about `target_len` px along the scan).
/// `to_image` receives the 2x3 affine map from crop pixels back to `gray`.
cv::Mat aligned_crop(const cv::Mat& gray, const cv::RotatedRect& box, double margin, int min_rows,
                     double target_len, cv::Matx23d& to_image);

/// `gray` rotated by `deg` (counter-clockwise) on a canvas large enough to hold
/// it, the empty corners filled with the mean of the border pixels. `to_image`
/// receives the map from rotated pixels back to `gray`.
cv::Mat rotate_expand(const cv::Mat& gray, double deg, cv::Matx23d& to_image);

/// The part of `gray` that is not flat: the bounding box of every 4 x 4 block
/// whose 3 x 3 block neighbourhood spans more than `min_range` grey levels (block
/// means, so sensor noise of a few levels averages out and a smooth backdrop's
/// gradient stays below it), grown by `margin_px` (a symbol's quiet zone) and
/// aligned to 8 px (ZXing's binariser blocks), clamped to the image. An empty
/// rectangle when nothing is textured.
/// @pre gray is CV_8UC1, non-empty.
cv::Rect textured_bounds(const cv::Mat& gray, int min_range = 12, int margin_px = 64);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_LOCALISE_H_
