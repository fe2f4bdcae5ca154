// The cross-view decision of the scan step: which GTIN, if any, a held item is
// charged as, from the reader's verdicts on the camera frames (wrist views) seen
// so far. Pure logic: no robot, no ledger; the runner feeds it frame by frame.
#ifndef CHECKOUT_SERVER_CHECKOUT_SCAN_EVIDENCE_H_
#define CHECKOUT_SERVER_CHECKOUT_SCAN_EVIDENCE_H_

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace checkout::runner {

/// One symbol the reader reported in one frame (checkout_barcode, reduced).
struct ViewRead {
  std::string gtin14;     ///< "" for symbols without a GTIN (ignored)
  std::string symbology;  ///< plugin.h names: "EAN-13", "UPC-E", "DataBarLimited", ...
  int verdict = 0;        ///< checkout_read_verdict
  int confirmations = 0;  ///< independent pieces of evidence in that frame (decoders)
};

/// What the scan step does next.
enum class ScanAction {
  kCharge,          ///< `gtin14` becomes a line item
  kLookAgain,       ///< present another view
  kNeedsAttention,  ///< a person must decide (`reason`)
  kNotFound,        ///< no GTIN has the evidence: place back and regrasp
};

/// The decision after a frame, with why.
struct ScanDecision {
  ScanAction action = ScanAction::kLookAgain;
  std::string gtin14;  ///< the GTIN charged, or the one the reason is about
  std::string reason;  ///< for kNeedsAttention and kNotFound
  int view = -1;       ///< kCharge: the frame whose read is recorded with the line
};

/// Bounds of the cross-view confirmation.
struct ScanRules {
  /// Frames after a GTIN's first sighting in which the confirmation must come
  /// for a GTIN that is not in the catalogue; then the item needs a person.
  int confirm_views = 4;
};

/// True for symbologies whose reads need a second frame even when both
/// decoders agree: few digits or weak structure (UPC-E, EAN-8, ITF, ITF-14,
/// DataBar Limited).
bool is_weak_symbology(const std::string& symbology);

/// Accumulates the evidence on one held item across frames.
///
/// Evidence: a frame's ACCEPTED or UNCONFIRMED read of a GTIN counts; CONFLICT
/// and BAD_CHECK reads (the reader's own rejections, partial symbols among them)
/// count for nothing. A GTIN is charged when
///  - it is in the catalogue, not weak, and one frame ACCEPTED it with
///    independent evidence (confirmations >= 2: both decoders); or
///  - two frames saw it (an ACCEPTED read in one of them; for a catalogue GTIN
///    of a strong symbology two UNCONFIRMED reads also suffice).
/// A GTIN "stands" when one frame accepted it with confirmations >= 2 or two
/// frames saw it; two different standing GTINs on one item are a conflict:
/// needs_attention, never a choice. A GTIN not in the catalogue that one frame
/// ACCEPTED and no second frame confirms within ScanRules::confirm_views frames
/// (or before the views run out): needs_attention "unknown item". When the views run out (finish())
/// a GTIN seen in one frame only is not charged: kNotFound, and the runner regrasps.
class ScanEvidence {
 public:
  /// @param in_catalogue tells whether a GTIN-14 is a known product.
  explicit ScanEvidence(std::function<bool(const std::string&)> in_catalogue, ScanRules rules = {});

  /// Adds the reads of the next frame and decides. After a kCharge or
  /// kNeedsAttention the item is decided; further frames are not expected.
  ScanDecision add_view(const std::vector<ViewRead>& reads);

  /// The decision when no more frames will come.
  ScanDecision finish() const;

  /// Frames added so far.
  int views() const { return views_; }

  /// The frame of the one sighting of a catalogue GTIN that no other frame has
  /// seen, when no other reading stands (finish() would say "read in one view
  /// only"): where a confirming view is worth taking. -1 otherwise.
  int lone_sighting() const;

 private:
  struct Seen {
    std::string symbology;
    std::set<int> frames;           // frames with an ACCEPTED or UNCONFIRMED read
    std::set<int> accepted_frames;  // frames with an ACCEPTED read
    bool independent = false;       // one frame accepted it with confirmations >= 2
    int first_frame = -1;
    int best_frame = -1;  // the frame to record: accepted, most confirmations
    int best_confirmations = -1;
  };
  bool in_catalogue(const std::string& gtin) const;
  bool stands(const Seen& s) const;
  bool chargeable(const std::string& gtin, const Seen& s) const;

  std::function<bool(const std::string&)> in_catalogue_fn_;
  mutable std::map<std::string, bool> catalogue_cache_;
  ScanRules rules_;
  std::map<std::string, Seen> seen_;
  int views_ = 0;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_SCAN_EVIDENCE_H_
