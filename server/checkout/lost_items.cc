#include "checkout/lost_items.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "checkout/table_footprint.h"

namespace checkout::runner {

void LostItems::lost_on_the_way(const std::string& gtin14, const std::string& label) {
  on_the_way_.push_back({gtin14, label});
}

void LostItems::charged(const std::string& gtin14) {
  const auto again = std::find_if(on_the_way_.begin(), on_the_way_.end(),
                                  [&](const Lost& l) { return l.gtin14 == gtin14; });
  if (again != on_the_way_.end()) on_the_way_.erase(again);
}

void LostItems::before_grasp(const std::vector<TableBlob>& blobs, const checkout_grasp& g) {
  last_grasp_ = {};
  grasp_tops_ = frame_tops_;
  grasp_ = g;
  if (frame_cells_ < 0) return;
  const int k = nearest_blob(blobs, g.pose.position[0], g.pose.position[1]);
  if (k < 0) return;
  const auto grasped = std::span(blobs).subspan(k, 1);
  last_grasp_ = {frame_cells_, covered_cells(grasped, config_.cell_m), frame_volume_,
                 covered_volume(grasped, config_.cell_m / 2)};
}

void LostItems::after_attempt(const std::string& how,
                              const std::optional<std::array<double, 3>>& bagged_pack_m) {
  pending_.reset();
  // A bag takes an item away: the table before the suspicion is no measure any more.
  if (how == "bagged") regain_.reset();
  // two_items: the fingers closed on two items and let go; a neighbour the
  // closing pushed off the table is as gone as one a missed grasp knocked off.
  if (how != "slipped" && how != "dropped" && how != "collision" && how != "missed" &&
      how != "bagged" && how != "barcode_not_found" && how != "two_items" && how != "squeezed_out")
    return;
  const bool bagged = how == "bagged";
  Pending next;
  next.before = last_grasp_;
  next.expected = last_grasp_.all - (bagged ? last_grasp_.item : 0);
  next.how = how;
  if (bagged && bagged_pack_m) {
    next.bagged_face_cells = largest_face_cells(*bagged_pack_m, config_.cell_m);
    next.reach = pack_reach(grasp_, *bagged_pack_m, config_.bag_reach_margin_m);
    next.cells = std::move(grasp_tops_);
  }
  pending_ = std::move(next);
  grasp_tops_.clear();
}

void LostItems::recount(bool pose_known, const std::vector<TableBlob>& blobs, nlohmann::json* event) {
  frame_cells_ = pose_known ? covered_cells(blobs, config_.cell_m) : -1;
  // Cells half as wide: a cell an edge cuts counts whole, and a volume's error
  // grows with the edges' height, a footprint's does not.
  frame_volume_ = pose_known ? covered_volume(blobs, config_.cell_m / 2) : 0;
  frame_tops_ = pose_known ? cell_tops(blobs, config_.cell_m) : std::vector<CellTop>{};
  nlohmann::json withdrawn;
  if (regain_ && frame_cells_ >= regain_->all && frame_volume_ >= regain_->volume) {
    withdrawn = {{"suspicion", *suspicion_},
                 {"cells_now", frame_cells_},
                 {"cells_before", regain_->all},
                 {"volume_now_cm3", std::round(1e6 * frame_volume_)},
                 {"volume_before_cm3", std::round(1e6 * regain_->volume)}};
    suspicion_.reset();
    regain_.reset();
  }
  judge_pending(event);
  if (!withdrawn.is_null()) (*event)["withdrawn"] = withdrawn;
}

void LostItems::judge_pending(nlohmann::json* event) {
  const std::optional<Pending> p = pending_;
  pending_.reset();
  if (!p || p->before.item <= 0 || frame_cells_ < 0) return;
  const int now = frame_cells_, missing = p->expected - now;
  *event = {{"after", p->how},
            {"cells_before", p->before.all},
            {"cells_expected", p->expected},
            {"cells_now", now},
            {"item_cells", p->before.item},
            {"cell_m", config_.cell_m},
            {"volume_before_cm3", std::round(1e6 * p->before.volume)},
            {"item_volume_cm3", std::round(1e6 * p->before.item_volume)},
            {"volume_now_cm3", std::round(1e6 * frame_volume_)}};
  // Set down squeezed out of the hand, it is placed back as an unread one is.
  const bool placed_back = p->how == "barcode_not_found" || p->how == "squeezed_out",
             bagged = p->how == "bagged";
  const double cm2 = 1e4 * config_.cell_m * config_.cell_m;
  if (p->bagged_face_cells >= 0)
    (*event)["bagged_face_cm2"] = std::round(p->bagged_face_cells * cm2);
  FarChange far;  // what changed beyond the bagged item's reach
  if (p->reach) {
    far = far_change(p->cells, frame_tops_, *p->reach, config_.cell_m);
    (*event)["reach_cm"] = std::round(100 * p->reach->radius_m);
    (*event)["far_gone_cm2"] = std::round(1e4 * far.gone_m2);
    (*event)["new_cm2"] = std::round(1e4 * far.new_m2);
    (*event)["far_lost_cm3"] = std::round(1e6 * far.lost_m3);
    (*event)["gained_cm3"] = std::round(1e6 * far.gained_m3);
  }
  // What the bag uncovered beyond the most the bagged item could cover.
  const double beyond_bagged =
      p->bagged_face_cells >= 0 ? (p->before.all - now - p->bagged_face_cells) * cm2 : 0;
  const double less_volume =
      p->before.volume - (bagged ? p->before.item_volume : 0) - frame_volume_;
  const double share = placed_back ? config_.placed_back_gone_share : config_.gone_share;
  // A slipped item was out of its blob, in the hand: back on the table it covers
  // about what it did, wherever the blob was, so a pile's size does not raise the bar.
  const bool slipped = p->how == "slipped" || p->how == "dropped";
  const double bar = slipped ? std::min(share * p->before.item, 1e4 * config_.slip_gone_m2 / cm2)
                             : share * p->before.item;
  // Dropped from the hand on the way to the bag, an item lands where it falls,
  // often on another face: one that fell over covers more and looks lower
  // (robot_sim evaluation seed, session 15, single #34: a soda bottle that stood
  // came to lie, 97 cm2 more covered and 186 cm3 less raised, nothing gone). Its
  // volume then says nothing; a neighbour it knocked off the table takes
  // footprint too (very-cluttered #1: 3 cm2 less covered, 417 cm3 less raised,
  // a duct tape roll gone).
  const bool fell_over =
      p->how == "dropped" && (now - p->expected) * cm2 >= 1e4 * config_.slip_gone_m2;
  // Placed back, its footprint shrinks on purpose (a box stood on its end, a tube
  // on its cap), its volume does not: half the blob's volume must go too (work
  // seed 4, cluttered #4 and very-cluttered #4: 62 and 63 of 67 and 66 cm2 less,
  // 7 and 29 cm3 more, nothing gone).
  const bool footprint_gone =
      missing >= bar && (!placed_back || less_volume >= std::min(config_.gone_volume_m3,
                                                                 0.5 * p->before.item_volume));
  char why[300];
  if (footprint_gone) {
    const char* what = slipped ? "an item slipped from the hand and is not on the table"
                       : p->how == "bagged" ? "an item left the table while another was bagged"
                       : placed_back        ? "an item placed back on the table unread is not on it"
                                            : "an item was knocked off the table by a failed grasp";
    std::snprintf(why, sizeof why,
                  "%s: the frame shows %.0f cm2 less of it covered than expected after the grasp "
                  "(%s), and the grasped item covered %.0f cm2",
                  what, missing * cm2, p->how.c_str(), p->before.item * cm2);
  } else if (bagged && beyond_bagged >= 1e4 * config_.bag_excess_m2) {
    std::snprintf(why, sizeof why,
                  "an item may have left the table while another was bagged: the frame showed "
                  "%.0f cm2 less of the table covered than before, and the bagged item's largest "
                  "face covers at most %.0f cm2",
                  (p->before.all - now) * cm2, p->bagged_face_cells * cm2);
  } else if (p->reach && far.gone_m2 - far.new_m2 >= config_.bag_far_gone_m2) {
    std::snprintf(why, sizeof why,
                  "an item may have left the table while another was bagged: the frame showed "
                  "%.0f cm2 of the table uncovered where the bagged item cannot have lain "
                  "(over %.0f cm from the grasp), and %.0f cm2 newly covered",
                  1e4 * far.gone_m2, 100 * p->reach->radius_m, 1e4 * far.new_m2);
  } else if (p->reach && far.lost_m3 - far.gained_m3 >= config_.bag_far_lost_m3) {
    std::snprintf(why, sizeof why,
                  "an item may have left the table while another was bagged: the frame showed "
                  "%.0f cm3 less raised where the bagged item cannot have lain (over %.0f cm from "
                  "the grasp), and %.0f cm3 more raised",
                  1e6 * far.lost_m3, 100 * p->reach->radius_m, 1e6 * far.gained_m3);
  } else if (bagged && less_volume >= config_.gone_volume_m3) {
    std::snprintf(why, sizeof why,
                  "an item may have left the table while another was bagged: the frame showed "
                  "%.0f cm3 less raised above the table than before, beyond the %.0f cm3 of the "
                  "grasped item and what touched it",
                  1e6 * less_volume, 1e6 * p->before.item_volume);
  } else if (less_volume >= config_.gone_volume_m3 && !fell_over) {
    std::snprintf(why, sizeof why,
                  "an item may have left the table: after an attempt that bagged nothing (%s) the "
                  "frame showed %.0f cm3 less raised above the table than before it",
                  p->how.c_str(), 1e6 * less_volume);
  } else {
    return;
  }
  (*event)["suspect"] = why;
  if (suspicion_) return;
  suspicion_ = why;
  // Nothing was bagged: everything the table held before the attempt is still
  // to be seen on it, and a frame that shows as much again (the item pushed back
  // into view, stood up again) withdraws the suspicion.
  if (!bagged) regain_ = p->before;
}

std::optional<std::string> LostItems::unaccounted_when_clear() const {
  if (on_the_way_.empty()) return suspicion_;
  std::string which;
  for (const Lost& l : on_the_way_) which += (which.empty() ? "" : ", ") + l.label;
  return "an item fell on the way to the bag and is not on the table: " + which +
         " was charged and voided when it fell";
}

void LostItems::clear() {
  on_the_way_.clear();
  suspicion_.reset();
  regain_.reset();
  pending_.reset();
}

}  // namespace checkout::runner
