#ifndef CHECKOUT_BARCODE_RETAIL_TORTURE_H_
#define CHECKOUT_BARCODE_RETAIL_TORTURE_H_

#include <opencv2/core.hpp>

#include <random>
#include <string>
#include <vector>

namespace checkout::barcode_retail {

/// One generated image of the wrong-read torture set.
struct TortureCase {
  std::string name;  ///< "<set>_<stem>_<kind>", unique in a set
  std::string kind;  ///< "cut-left-30", "finger-full", "finger-partial", "stretch", "mirror", ...
  std::string
      expect;     ///< the right text when the symbol is still whole, "" = must not accept anything
  cv::Mat image;  ///< 8-bit grey
};

/// The photo a case is made from and where its symbol is.
struct TortureSource {
  std::string name;      ///< "<set>_<stem>"
  std::string expected;  ///< the photo's expected text
  cv::Mat gray;
  cv::RotatedRect symbol;  ///< the accepted symbol's outline; width runs along the scan
};

/// The cases made from one photo, drawn from `rng`:
///  - cuts: the symbol hidden from one end with paper colour so that 10, 30,
///    50, 70, 90 % (each +-5 %, drawn) of its length stays visible, both sides
///    (must not accept);
///  - fingers: two skin-grey capsules 12-25 % of the symbol long across the
///    whole bar height at drawn places (must not accept), one across 35-45 %
///    of the height from the top or bottom (the right text);
///  - stretch along the scan by 0.7 or 1.4, mirror, low contrast (x0.25 plus
///    noise), Gaussian blur 1.8 px, rotation by a drawn angle (the right text).
/// Hidden parts reach 40 % of the length past the symbol's end, so that no
/// quiet zone or add-on is left to make a complete shorter symbol easy.
std::vector<TortureCase> make_torture_cases(const TortureSource& src, std::mt19937& rng);

/// The seed of the generator for one photo's cases: the set's `seed` and the
/// photo's name ("<set>_<stem>"), so that a photo's cases do not depend on
/// which other photos are in the set.
unsigned torture_case_seed(unsigned seed, const std::string& name);

/// How one case came out.
enum class TortureOutcome {
  kCorrect,       ///< the right text accepted, nothing else
  kAddonMissing,  ///< the right main number accepted, its add-on not (not a wrong item)
  kWrong,         ///< any other text accepted
  kHiddenRight,   ///< must-not-accept case, the photo's own number accepted: the cut or
                  ///< finger missed the bars (the outline was longer than them)
  kNothing,       ///< nothing accepted
};

/// "correct", "addon-missing", "WRONG", "hidden-right", "nothing".
const char* torture_outcome_name(TortureOutcome o);

/// Scores one case like the DEV photos (scoring.h's score_image): `expect` is
/// the case's label ("" = must not accept), `photo_text` the photo's expected
/// text, `accepted` what the reader accepted. On a must-not-accept case the
/// photo's own main number, with or without its add-on, is kHiddenRight.
TortureOutcome score_torture_case(const std::string& expect, const std::string& photo_text,
                                  const std::vector<std::string>& accepted);

/// The symbol's outline cut to the part of its length from `from` to `to`
/// (fractions 0..1 along the scan; outside 0..1 extends past its ends), and
/// `across` times its height.
cv::RotatedRect part_of(const cv::RotatedRect& symbol, double from, double to, double across);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_TORTURE_H_
