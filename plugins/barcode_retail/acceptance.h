#ifndef CHECKOUT_BARCODE_RETAIL_ACCEPTANCE_H_
#define CHECKOUT_BARCODE_RETAIL_ACCEPTANCE_H_

#include <array>
#include <set>
#include <string>
#include <vector>

#include "checkout/plugin.h"
#include "normalise.h"
#include "raw_read.h"

namespace checkout::barcode_retail {

/// Agreeing (decoder, view) reads, from both decoders, that outvote a lone read.
inline constexpr int kOutvoteMin = 3;

/// One normalised read of one view of the image by one decoder.
struct Observation {
  NormalisedRead read;
  Decoder decoder = Decoder::kZxing;
  int view = 0;                      ///< index of the view (crop, rotation) it came from
  std::array<Point, 4> corners{};    ///< in the pixels of the original image
};

/// A symbol after the acceptance rule, with the observations behind it.
struct Judged {
  NormalisedRead read;
  checkout_read_verdict verdict = CHECKOUT_READ_UNCONFIRMED;
  int confirmations = 0;             ///< distinct (decoder, view) pairs that agree
  int decoders = 0;                  ///< distinct decoders among them
  bool in_catalogue = false;
  std::vector<int> observations;     ///< indices into the input
};

/// The acceptance rule.
///  - A read whose check fails is BAD_CHECK and supports nothing.
///  - Reads agree when their main text (GTIN or element string) is equal; an
///    add-on is kept only if two sources read the same add-on.
///  - Two different symbols whose outlines overlap are a CONFLICT, both of them:
///    the rule does not pick between readings of one label. Two exceptions,
///    where the minority is marked CONFLICT and the other keeps its verdict:
///    a plain ITF read contained in a checked read (a short scan), and a
///    reading made by both decoders in >= kOutvoteMin views against a single
///    read or against fewer reads all from one decoder.
///  - Otherwise a symbol is ACCEPTED with >= 2 agreeing (decoder, view) reads,
///    or one read of a GTIN in `catalogue`; symbols without a check digit
///    (plain ITF) need both decoders. Anything else is UNCONFIRMED.
///  - zbar drops Code 128 FNC4: its read equal to an overlapping ZXing read with
///    the Latin-1 upper half folded down counts as agreeing with ZXing's text.
/// `catalogue` holds GTIN-14 strings.
std::vector<Judged> judge(const std::vector<Observation>& observations, const std::set<std::string>& catalogue);

/// True when the padded bounding boxes of two outlines intersect.
bool outlines_overlap(const std::array<Point, 4>& a, const std::array<Point, 4>& b);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_ACCEPTANCE_H_
