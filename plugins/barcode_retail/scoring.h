#ifndef CHECKOUT_BARCODE_RETAIL_SCORING_H_
#define CHECKOUT_BARCODE_RETAIL_SCORING_H_

#include <map>
#include <string>
#include <vector>

namespace checkout::barcode_retail {

/// Outcome of one image against its expected text.
enum class Outcome {
  kCorrect,       ///< the expected text was accepted and nothing else
  kWrong,         ///< some accepted text differs from the expected one
  kAddonMissing,  ///< the main number was accepted without the expected add-on
  kMissed,        ///< nothing accepted
};

const char* outcome_name(Outcome o);

/// Scores the accepted texts of one image. A main number accepted without its
/// add-on is not a wrong item (the GTIN is right) but not a full read either.
Outcome score_image(const std::string& expected, const std::vector<std::string>& accepted);

/// Counts per set.
struct Tally {
  int images = 0, correct = 0, wrong = 0, addon_missing = 0, missed = 0;
  int crashes_contained = 0, timeouts = 0, conflicts = 0, errors = 0;
  double total_ms = 0;
  void add(Outcome o);
  Tally& operator+=(const Tally& t);
};

/// A fixed-width table of the tallies, one row per set plus a total row.
std::string format_tallies(const std::map<std::string, Tally>& sets);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_SCORING_H_
