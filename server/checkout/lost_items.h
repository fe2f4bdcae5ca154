// Items that left the hand other than into the bag, as a robot can know them
// (issue 11 item 4): the runner asks a person rather than end "completed" while
// one of them may be on the floor.
#ifndef CHECKOUT_SERVER_CHECKOUT_LOST_ITEMS_H_
#define CHECKOUT_SERVER_CHECKOUT_LOST_ITEMS_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkout/plugin.h"
#include "checkout/table_check.h"
#include "checkout/table_footprint.h"

namespace checkout::runner {

/// Thresholds (config runner.fell).
struct FellConfig {
  /// An item that slipped from the hand is gone from the table when the next frame
  /// shows at least this share of its footprint (before its grasp) less covered.
  double gone_share = 0.6;
  /// ... or at least this much (m^2) less covered, however large the grasped blob
  /// (a pile): the item was out of it, in the hand, and wherever it falls on the
  /// table it covers about what it did. robot_sim work seeds (single 1-2 x 50,
  /// clutter 1-4 x 6; sessions 13 and 14 main): slips with the item still in view
  /// at most 21 cm^2 less; an antiseptic tube that slipped out of a pile's blob
  /// while presented and left the table, 46 cm^2 of the blob's 111 (the checkout
  /// had ended "completed"); items that fell out of view, 43-70 cm^2.
  double slip_gone_m2 = 30e-4;
  /// An item placed back unread is gone from the table when the next frame shows
  /// at least this share of its footprint less covered, and less volume raised by
  /// half its blob's (at most gone_volume_m3). Higher than gone_share: the
  /// place-back turns it on purpose, and a lying item stood on its end covers a
  /// fifth of what it did.
  double placed_back_gone_share = 0.9;
  /// An item may have left the table when the next frame shows at least this much
  /// less volume raised above it (m^3) than the frame before the attempt, less,
  /// after a bag, all the grasped blob held (the bagged item is somewhere in it,
  /// and no bigger): the footprint rules above scale with the grasped blob, which
  /// in a pile is the whole pile. Then a table that looks clear is not believed (a
  /// person looks). robot_sim work seeds 1-2, clutter: after 54 attempts that bagged
  /// nothing in checkouts with nothing gone, -65..+58 cm^3 less, but for two (220
  /// and 318 cm^3 less, the footprint 91 and 74 cm^2 larger, as when an item falls
  /// over); where an item went, 178..789 cm^3 less. The smallest catalogue item is
  /// 42 cm^3 (blister plasters).
  double gone_volume_m3 = 100e-6;
  /// After a bag, an item may have left the table when the table shows at least
  /// this much (m^2) less covered than before beyond what the bagged item's
  /// largest face can cover (from its pack size in the catalogue; no rule without
  /// one). The rules above measure against the grasped blob, which in a pile holds
  /// the neighbour knocked off with it. robot_sim work seeds 1-2 single x 50 and
  /// 1-4 clutter x 6 (308 bags, session 13's final build): nothing gone, at most
  /// 4 cm^2 beyond the face; an item gone meanwhile, 20, 40 and 53 cm^2 (one of
  /// them ended "completed" before this rule).
  double bag_excess_m2 = 12e-4;
  /// After a bag, an item may have left the table when the frame shows at least
  /// this much (m^2) of it uncovered farther from the grasp than the bagged item
  /// reaches (pack_reach: its farthest corner from a grasp between its pads, from
  /// the catalogue's pack size, plus bag_reach_margin_m), beyond what it shows
  /// newly covered anywhere: a neighbour that shifted covers about what it
  /// uncovered, one that left does not. The face rule above counts what the whole
  /// table lost, and a large bagged item's face hides a small neighbour's
  /// footprint. robot_sim work seeds 1-2 single x 50 and 1-4 clutter x 6 (223 bags,
  /// main 9577175): nothing gone, at most 5 cm^2 (single: 0); no item gone was
  /// caught by it alone.
  double bag_far_gone_m2 = 12e-4;
  /// ... or at least this much volume (m^3) lost over cells beyond the reach, less
  /// the volume gained anywhere: an item that left the top of a pile leaves the
  /// cells under it covered, and a pile's blob holds it, so neither the face nor
  /// the blob's volume tells. The same 223 bags: nothing gone, at most 45 cm^3
  /// (single: 0); very-cluttered seed 4 #5, a tums bottle lying on a tube 20 cm
  /// from the band-aid box bagged, knocked off while the box was presented: 266
  /// cm^3 (the checkout had ended "completed").
  double bag_far_lost_m3 = 100e-6;
  /// Added to the bagged item's reach (m): an item's edge pixels scatter a cell or
  /// two beyond it. The same bags, nothing gone, at most beyond the reach with a
  /// margin of 0 / 1 / 2 cm: 98 / 86 / 45 cm^3.
  double bag_reach_margin_m = 0.02;
  /// Footprints are counted in square cells of this side on the table (m).
  double cell_m = 0.01;
};

/// Two ways an item leaves the hand unseen:
/// - on the way to the bag, after it was read and charged (the sale is voided):
///   the bag is beside the table, so it is unaccounted for until the same code is
///   charged again (it fell back on the table and was read anew);
/// - a slip from the hand above the table, a neighbour knocked off it by a
///   collision, a missed grasp or a bag, or an item placed back unread that
///   rolled off (robot_sim: a tube off the edge, or into the bag uncharged): the
///   next frame shows the table covered
///   about as before the grasp (less the bagged item's footprint), or it shows the
///   table uncovered by about an item's footprint (the grasped one's is the
///   measure). Only the frame right after the attempt can tell: a later bag of
///   another item would hide it.
class LostItems {
 public:
  explicit LostItems(const FellConfig& config) : config_(config) {}

  /// Read, charged, then voided: it left the hand on the way to the bag.
  void lost_on_the_way(const std::string& gtin14, const std::string& label);
  /// A code charged again: an item lost on the way that lay on the table after all.
  void charged(const std::string& gtin14);

  /// Call before executing grasp `g` planned on the frame last given to
  /// recount(), whose table check gave `blobs`.
  void before_grasp(const std::vector<TableBlob>& blobs, const checkout_grasp& g);
  /// How the last grasp ended, as a failure kind ("slipped", "dropped" = let go
  /// on the way to the bag, a robot fault; "collision",
  /// "missed", "barcode_not_found" = placed back unread, "two_items" = the
  /// fingers closed on two and let go, "squeezed_out" = set down as it slid out
  /// of the hand, ...) or "bagged". Other kinds are not
  /// recounted.
  /// `bagged_pack_m`: the bagged item's pack sides (m) when the catalogue has them.
  void after_attempt(const std::string& how,
                     const std::optional<std::array<double, 3>>& bagged_pack_m = std::nullopt);

  /// Call on every frame, before asking unaccounted_when_clear() (pose_known: the
  /// frame's camera pose is known, so its blobs stand on the table). After an
  /// attempt, a recount: when it says an item may be gone from the table, the
  /// first such reason is kept as the suspicion. `event` receives the recount
  /// (the table.recount event's payload, with `suspect` when it raised one) when
  /// there was one to make.
  /// Not a stop: the footprint rules misfire in piles (robot_sim work seed 1
  /// very-cluttered #1 and #4: "left while another was bagged", "knocked off",
  /// nothing gone, and the checkout stopped with items on the table), and an item
  /// that falls over can seem to lose volume. The checkout bags what it can and
  /// asks a person instead of ending "completed".
  /// A suspicion after an attempt that bagged nothing is withdrawn (`event`'s
  /// `withdrawn`) by a later frame, before any bag, that covers at least the cells
  /// and the volume of the frame before that attempt: what seemed gone is back in
  /// view. robot_sim work seeds (31 such suspicions, five builds, by the frames'
  /// raised pixels): 4 regained, all with nothing gone; no item truly gone did.
  void recount(bool pose_known, const std::vector<TableBlob>& blobs, nlohmann::json* event);
  /// When the frame shows the table clear: the reason it cannot be believed, or
  /// nothing. An item lost on the way to the bag and not charged again, else the
  /// suspicion.
  std::optional<std::string> unaccounted_when_clear() const;
  /// The first recount's reason to think an item left the table, if any.
  const std::optional<std::string>& suspicion() const { return suspicion_; }

  /// A person saw to the table: nothing is unaccounted for.
  void clear();

 private:
  struct Lost {
    std::string gtin14, label;
  };
  struct Cover {
    int all = 0, item = 0;   // covered cells of the frame, of the grasped item
    double volume = 0;       // the frame's covered volume, m^3
    double item_volume = 0;  // the grasped blob's, m^3
  };
  FellConfig config_;
  std::vector<Lost> on_the_way_;
  struct Pending {
    Cover before;
    int expected = 0;  // cells the next frame should cover
    std::string how;
    double bagged_face_cells = -1;  // the most the bagged item covered; -1: unknown
    std::optional<GraspReach> reach;  // where the bagged item lay, when its pack is known
    std::vector<CellTop> cells;       // the frame before the grasp
  };
  int frame_cells_ = -1;  // covered cells of the last frame; -1: pose unknown
  double frame_volume_ = 0;
  Cover last_grasp_;
  std::vector<CellTop> frame_tops_, grasp_tops_;  // the last frame's, the last grasp's frame's
  checkout_grasp grasp_{};
  // The recount of the pending attempt, if any (recount's rules).
  void judge_pending(nlohmann::json* event);

  std::optional<Pending> pending_;
  std::optional<std::string> suspicion_;
  // The frame before the attempt the suspicion followed, while nothing was bagged
  // since it: a frame covering as much again withdraws the suspicion.
  std::optional<Cover> regain_;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_LOST_ITEMS_H_
