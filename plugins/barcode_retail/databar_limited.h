#ifndef CHECKOUT_BARCODE_RETAIL_DATABAR_LIMITED_H_
#define CHECKOUT_BARCODE_RETAIL_DATABAR_LIMITED_H_

#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "raw_read.h"

namespace checkout::barcode_retail {

/// GS1 DataBar Limited (ISO/IEC 24724:2011, 5.3.2): a GTIN-14 with indicator 0
/// or 1 in 46 elements, 74 modules: left guard (space 1, bar 1), left data
/// character (14 elements, 26 modules), check character (14, 18), right data
/// character (14, 26), right guard (space 1, bar 1). Neither ZXing 1.4 nor
/// zbar 0.23 reads it; this is our own decoder.
inline constexpr int kLimitedElements = 46;
inline constexpr int kLimitedModules = 74;

/// Element widths (modules, starting with the guard's space) of the symbol for
/// `gtin14` (14 digits, valid check digit, indicator 0 or 1). For tests: the
/// encoder the decoder is checked against.
/// @throws std::invalid_argument for anything else.
std::array<int, kLimitedElements> encode_databar_limited(const std::string& gtin14);

/// Decodes 45 runs (pixels; from the first bar, i.e. without the guard's
/// leading space, which merges with the quiet zone): the GTIN-14, or nullopt
/// when the widths do not form a valid symbol (characters out of range, check
/// character not matching the data's mod-89 checksum).
std::optional<std::string> decode_databar_limited_runs(const double* runs45);

/// Scans rows of a view whose bars stand upright (and, when not `aligned`,
/// its columns too) for DataBar Limited symbols, in both directions. A symbol
/// is reported when >= 2 scan rows decode it to the same GTIN. Text is
/// "01" + GTIN-14, format "DataBarLimited", decoder kOwnLimited.
/// @pre gray is CV_8UC1.
RawReads read_databar_limited(const cv::Mat& gray, bool aligned);

/// Draws the symbol for tests: `module_px` pixels per module, bars `height`
/// px, `quiet` modules of paper each side, dark 30 on light 220.
cv::Mat render_databar_limited(const std::string& gtin14, int module_px, int height, int quiet);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_DATABAR_LIMITED_H_
