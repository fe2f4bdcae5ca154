#ifndef CHECKOUT_BARCODE_RETAIL_READER_VIEWS_H_
#define CHECKOUT_BARCODE_RETAIL_READER_VIEWS_H_

// Internal to reader.cc: the views the reader cuts from a frame (what gets
// decoded) and the geometry that maps reads in them back to the frame.

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "acceptance.h"
#include "enhance.h"
#include "localise.h"
#include "raw_read.h"

namespace checkout::barcode_retail {

/// Decoders need a few parallel scan lines; thinner inputs are scan-line strips.
constexpr int kMinRows = 32;
/// Frames above this are only decoded through localised crops in fast mode:
/// a full 2 MP decode costs 25-60 ms per decoder.
constexpr double kFullFrameMaxPixels = 1.0e6;

/// One decoder input cut from the frame, and how its pixels map back.
struct View {
  cv::Mat image;
  cv::Matx23d to_image;  ///< view pixels -> original pixels
  std::string name;
  bool aligned = false;           ///< turned so the bars stand upright
  int candidate = -1;             ///< localiser region it was cut from, or -1
  Filter filter = Filter::kNone;  ///< enhancement filter applied after sampling
  bool fine = false;              ///< sampled finer than usual (enhancement round)
  /// zbar decodes only this part of `image` (nullopt: all of it; an empty
  /// rectangle: none of it). See whole_view().
  std::optional<cv::Rect> zbar_part;
};

/// `m` followed by the axis scaling `f` of a full view (which has no rotation):
/// rotated pixels -> stretched full view -> original.
cv::Matx23d then_scale(const cv::Matx23d& m, const cv::Matx23d& f);

/// `p` mapped through the affine `m`.
Point map_point(const cv::Matx23d& m, Point p);

/// The image itself, stretched across its thin side if it is a strip.
View full_view(const cv::Mat& gray);

/// The whole frame; in a frame over kFullFrameMaxPixels zbar scans only its
/// textured part (textured_bounds()).
View whole_view(const cv::Mat& gray);

/// `v` through `f`, named after both.
/// @pre for Filter::kDeblur, `v` was sampled from the deconvolved photo.
View filtered(const View& v, Filter f);

/// Deconvolves `gray` around `c` into `out`, which holds the deconvolved photo
/// where it has been made so far.
/// @pre out has the size and type of gray.
void deblur_region(const cv::Mat& gray, const Candidate& c, cv::Mat& out);

/// `full` (a full view) rotated by `deg` on a canvas large enough to hold it
/// (rotate_expand()), named `name`.
View rotated_view(const View& full, double deg, std::string name);

/// `whole` (a full view) sampled twice as finely (cubic), named "up2".
View doubled_view(const View& whole);

/// The full view `full` with a quiet zone added all round.
View padded_view(const View& full);

/// An upright crop of `gray` around `box` (aligned_crop()), named `name`.
View crop_view(const cv::Mat& gray, const cv::RotatedRect& box, double margin, double target_len,
               std::string name);

/// A box around what a decoder claimed, in original pixels, oriented along the
/// direction `t` (radians).
/// @pre pts is non-empty.
cv::RotatedRect box_along(const std::vector<Point>& pts, double t);

/// box_along() the scan direction of the view `v` the points were read in.
cv::RotatedRect box_along_scan(const std::vector<Point>& pts, const View& v);

/// The box to re-read `o` (read in `v`) from; `found` are the localiser's
/// regions.
cv::RotatedRect box_of_read(const Observation& o, const View& v,
                            const std::vector<Candidate>& found);

/// The corners of `r`, clockwise from top-left.
std::array<Point, 4> corners_of(const cv::RotatedRect& r);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_READER_VIEWS_H_
