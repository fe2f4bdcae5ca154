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
  /// Bars of the same symbol continue past the decoded extent (partial.h): the
  /// read covers part of a longer symbol and supports nothing.
  bool partial = false;
  /// Read in a deconvolved view (Filter::kDeblur). Deconvolution rings at
  /// sharp steps (an occluder's edge): it makes edges the photo does not have.
  bool deconvolved = false;
};

/// Plain ITF lengths (digits) accepted by default: those of the DEV labels
/// (ITF-10, 8 digits). ITF has no length field and no check digit; a short
/// scan of a cut ITF-14 or ITF-10 is a valid shorter ITF (6 digits, the
/// decoders' shortest, in 5 of the 6 torture-set misreads).
inline const std::set<size_t> kDefaultItfLengths = {8, 10};

/// Which decoder's repeats in several views of one frame may accept a strong
/// symbology on their own (one piece of evidence, confirmations 1).
enum class OneDecoder { kAny, kZxingOnly, kNone };

/// A symbol after the acceptance rule, with the observations behind it.
struct Judged {
  NormalisedRead read;
  checkout_read_verdict verdict = CHECKOUT_READ_UNCONFIRMED;
  /// Independent pieces of evidence: distinct decoders that agree. All views
  /// (crops, paddings, filters) of one frame by one decoder are one piece.
  int confirmations = 0;
  int views = 0;                     ///< distinct (decoder, view) pairs that agree
  int decoders = 0;                  ///< distinct decoders among them (== confirmations)
  bool partial = false;              ///< some read of it covered part of a longer symbol
  bool nested = false;               ///< its region lies inside a longer read's region
  bool in_catalogue = false;
  std::vector<int> observations;     ///< indices into the input
};

/// True for the short or weakly structured symbologies (UPC-E, EAN-8, ITF,
/// ITF-14, DataBar Limited): the partial-symbol test applies to them, and the
/// runner wants a second frame for them.
bool is_weak_symbology(const std::string& symbology);

/// The acceptance rule (the evidence table is in the README).
///  - A read whose check fails is BAD_CHECK and supports nothing.
///  - A reading any of whose reads is partial (bars continue past its decoded
///    extent) is CONFLICT, whatever its check digit; it still vetoes an
///    overlapping reading made by one decoder only.
///  - Evidence is counted in decoders, not views: `confirmations` = distinct
///    decoders. A strong symbology is ACCEPTED with both decoders, or with one
///    decoder in >= 2 views (one piece of evidence, confirmations = 1: the
///    runner must see it in another frame). UPC-E, EAN-8 and plain ITF need
///    both decoders; ITF-14 and DataBar Limited are weak (is_weak_symbology:
///    the runner wants a second frame) but take one decoder's repeats as one
///    piece like the strong ones. The catalogue lowers no bar.
///  - Reads agree when their main text (GTIN or element string) is equal; an
///    add-on is kept only if two sources read the same add-on.
///  - Two different symbols whose outlines overlap are a CONFLICT, both of them:
///    the rule does not pick between readings of one label. Two exceptions,
///    where the minority is marked CONFLICT and the other keeps its verdict:
///    a plain ITF read contained in a checked read (a short scan), and a
///    reading made by both decoders in >= kOutvoteMin views against a single
///    read or against fewer reads all from one decoder.
///  - A reading whose region lies inside a longer overlapping reading's region
///    (nested) is CONFLICT; the longer one keeps its verdict only when both
///    decoders made it. Anything else is UNCONFIRMED.
///  - zbar drops Code 128 FNC4: its read equal to an overlapping ZXing read with
///    the Latin-1 upper half folded down counts as agreeing with ZXing's text.
/// `catalogue` holds GTIN-14 strings; it only sets Judged::in_catalogue.
///  - A reading seen only in deconvolved views needs both decoders (the
///    filter's ringing made ean13-1/3.png, its end painted over, read
///    8480000823236 by ZXing alone).
///  - A plain ITF reading (no check digit) is accepted only at a length in
///    `itf_lengths`.
/// `one_decoder` says whose repeats alone may accept a strong symbology:
/// kZxingOnly in the sweep, whose views are rotations of one frame (90 deg
/// multiples the same pixels to a decoder: sweep 22.5 deg accepted zbar's
/// 2041813002834 for ean13-1/37.png from rot45/90/180/270); ZXing's outline
/// spans the symbol, so its reads are the ones the partial and nested tests
/// can check. kNone: every acceptance needs both decoders.
std::vector<Judged> judge(const std::vector<Observation>& observations, const std::set<std::string>& catalogue,
                          OneDecoder one_decoder = OneDecoder::kAny,
                          const std::set<size_t>& itf_lengths = kDefaultItfLengths);

/// True when the padded bounding boxes of two outlines intersect.
bool outlines_overlap(const std::array<Point, 4>& a, const std::array<Point, 4>& b);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_ACCEPTANCE_H_
