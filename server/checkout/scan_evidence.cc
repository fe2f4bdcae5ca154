#include "checkout/scan_evidence.h"

#include <stdexcept>
#include <utility>

#include "checkout/plugin.h"

namespace checkout::runner {

bool is_weak_symbology(const std::string& s) {
  return s == "UPC-E" || s == "EAN-8" || s == "ITF" || s == "ITF-14" || s == "DataBarLimited";
}

ScanEvidence::ScanEvidence(std::function<bool(const std::string&)> in_catalogue, ScanRules rules)
    : in_catalogue_fn_(std::move(in_catalogue)), rules_(rules) {
  if (!in_catalogue_fn_) throw std::invalid_argument("ScanEvidence: no catalogue lookup");
  if (rules_.confirm_views < 1)
    throw std::invalid_argument("ScanEvidence: confirm_views must be >= 1");
}

bool ScanEvidence::in_catalogue(const std::string& gtin) const {
  auto it = catalogue_cache_.find(gtin);
  if (it == catalogue_cache_.end())
    it = catalogue_cache_.emplace(gtin, in_catalogue_fn_(gtin)).first;
  return it->second;
}

bool ScanEvidence::stands(const Seen& s) const { return s.independent || s.frames.size() >= 2; }

bool ScanEvidence::chargeable(const std::string& gtin, const Seen& s) const {
  const bool known = in_catalogue(gtin);
  const bool weak = is_weak_symbology(s.symbology);
  // One frame, both decoders: enough for a known product of a strong symbology.
  if (known && !weak && s.independent) return true;
  if (s.frames.size() < 2) return false;
  // Two frames are two independent looks; at least one must have been accepted
  // by the reader, unless the product is known and the symbology strong.
  return !s.accepted_frames.empty() || (known && !weak);
}

ScanDecision ScanEvidence::add_view(const std::vector<ViewRead>& reads) {
  const int frame = views_++;
  for (const ViewRead& r : reads) {
    if (r.gtin14.empty()) continue;
    if (r.verdict != CHECKOUT_READ_ACCEPTED && r.verdict != CHECKOUT_READ_UNCONFIRMED) continue;
    Seen& s = seen_[r.gtin14];
    if (s.first_frame < 0) s.first_frame = frame, s.symbology = r.symbology;
    s.frames.insert(frame);
    const bool accepted = r.verdict == CHECKOUT_READ_ACCEPTED;
    if (accepted) s.accepted_frames.insert(frame);
    if (accepted && r.confirmations >= 2) s.independent = true;
    const int rank = (accepted ? 100 : 0) + r.confirmations;
    if (rank > s.best_confirmations) s.best_confirmations = rank, s.best_frame = frame;
  }
  // Two standing readings of one item: never pick one.
  std::vector<std::string> standing;
  for (const auto& [gtin, s] : seen_)
    if (stands(s)) standing.push_back(gtin);
  if (standing.size() >= 2) {
    std::string list;
    for (const std::string& g : standing) list += (list.empty() ? "" : ", ") + g;
    return {ScanAction::kNeedsAttention, standing.front(),
            "conflicting barcodes on one item: " + list, frame};
  }
  for (const auto& [gtin, s] : seen_)
    if (chargeable(gtin, s)) return {ScanAction::kCharge, gtin, "", s.best_frame};
  // An unknown GTIN that two decoders agreed on gets a bounded number of frames
  // to be confirmed in. One decoder's read in one frame is not evidence of an
  // unknown item: far likelier a misread (robot_sim evaluation seed, session 14:
  // a cough syrup read once as 06134022000435 was set aside after 4 more views
  // that read nothing). It is treated as a lone sighting: views beside it, then
  // "read in one view only" and a regrasp.
  for (const auto& [gtin, s] : seen_)
    if (!in_catalogue(gtin) && s.independent && frame - s.first_frame >= rules_.confirm_views)
      return {ScanAction::kNeedsAttention, gtin,
              "unknown item: " + gtin +
                  " is not in the catalogue and no second view confirmed it in " +
                  std::to_string(rules_.confirm_views) + " more views",
              frame};
  return {ScanAction::kLookAgain, "", "", frame};
}

int ScanEvidence::lone_sighting() const {
  int frame = -1;
  for (const auto& [gtin, s] : seen_) {
    if (stands(s)) return -1;
    // An unknown GTIN two decoders agreed on needs a person anyway; one only
    // unconfirmed is nothing (finish()); one decoder's is a lone sighting.
    if (!in_catalogue(gtin)) {
      if (s.independent) return -1;
      if (s.accepted_frames.empty()) continue;
    }
    if (frame < 0) frame = s.best_frame;
  }
  return frame;
}

ScanDecision ScanEvidence::finish() const {
  for (const auto& [gtin, s] : seen_)
    if (!in_catalogue(gtin) && s.independent)
      return {ScanAction::kNeedsAttention, gtin,
              "unknown item: " + gtin + " is not in the catalogue and no second view confirmed it",
              -1};
  if (!seen_.empty()) {
    std::string list;
    for (const auto& [gtin, s] : seen_) list += (list.empty() ? "" : ", ") + gtin;
    return {ScanAction::kNotFound, "", "read in one view only, not charged: " + list, -1};
  }
  return {ScanAction::kNotFound, "", "no barcode read", -1};
}

}  // namespace checkout::runner
