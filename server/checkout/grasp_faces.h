// Which pair of an item's faces a grasp closes on, as far as a depth frame and the
// grasp itself tell: no item identities, no simulator truth. The runner keeps the
// pairs already tried on an unread item so that the next grasp can take another
// (issue 11, item 1: the pads hid the label; the same faces would hide it again).
#ifndef CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_
#define CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_

#include <array>
#include <nlohmann/json.hpp>
#include <vector>

#include "checkout/plugin.h"
#include "checkout/table_check.h"

namespace checkout::runner {

/// How the closing axis lies against the item's long horizontal axis in the frame.
enum class FaceAxis { kUnknown = -1, kAcross = 0, kAlong = 1 };

/// A face pair: the distance between the two faces (the grasp's spread) and the
/// closing axis against the item's long axis. A box has three pairs, which differ
/// in width or, lying, in axis; a lying cylinder has its mantle (across) and its
/// ends (along).
struct FacePair {
  double width_m = 0;
  FaceAxis axis = FaceAxis::kUnknown;
};

/// The face pair `g` closes on. The long axis comes from the raised points of the
/// blob under the grasp's contact midpoint (pixels), within `radius_m` of it
/// (an item in clutter: its neighbours in one blob lie farther off); an outline
/// less than 1.5 times as long as wide has no long axis (kUnknown).
/// @pre `blobs` come from check_table on `frame`.
FacePair face_pair_of(const checkout_grasp& g, const checkout_depth_frame& frame,
                      const std::vector<TableBlob>& blobs, double radius_m = 0.08);

/// Same pair: widths within `tolerance_m` and the same axis (either unknown
/// counts as the same).
bool same_face_pair(const FacePair& a, const FacePair& b, double tolerance_m);

nlohmann::json to_json(const FacePair& f);

/// The face pairs grasped with no read, for the whole checkout. The runner cannot
/// tell items apart, only where it grasped, and a place-back sets an item down
/// where it was picked up: an item is remembered by that spot. In clutter the next
/// grasp after a place-back is often on another item, and the unread one comes back
/// later: forgotten then, its hidden label was hidden again by the same pads (work
/// seeds, session 8: 15-25 % of unread scans repeated an earlier spot and pair).
class UnreadGrasps {
 public:
  /// @param radius_m grasps closer than this (horizontally) are on the same item
  /// @param tolerance_m same_face_pair's width tolerance
  UnreadGrasps(double radius_m, double tolerance_m) : radius_(radius_m), tolerance_(tolerance_m) {}

  /// No view read while the hand held the item at `spot` across `pair`.
  void add(const std::array<double, 2>& spot, const FacePair& pair);
  /// A grasp at `spot` across `pair` would take faces already tried on an item there.
  bool tried(const std::array<double, 2>& spot, const FacePair& pair) const;
  /// An item grasped at `spot` went into the bag: what was remembered near it was
  /// most likely that item. (A neighbour's record lost with it costs only a preference.)
  void forget_near(const std::array<double, 2>& spot);
  /// The pairs remembered near `spot`, for the ledger's event.
  nlohmann::json near(const std::array<double, 2>& spot) const;
  bool empty() const { return tried_.empty(); }

 private:
  bool is_near(const std::array<double, 2>& a, const std::array<double, 2>& b) const;

  struct Tried {
    std::array<double, 2> spot;
    FacePair pair;
  };
  double radius_, tolerance_;
  std::vector<Tried> tried_;
};

/// Where a grasp lies on the table (horizontally), which is all the runner knows
/// of which item it is on.
std::array<double, 2> spot_of(const checkout_grasp& g);

/// Which grasp to execute: the first (best ranked) usable one that does not take a
/// face pair tried unread at its spot, unless the planner saw it colliding and the
/// best usable grasp free; when none, the best usable grasp (the place-back turned
/// the item, so the same faces may show the label now). -1 when nothing is usable.
/// @param usable false for a grasp that already failed on this item (tabu)
/// @pre `faces[i]` is the face pair of `grasps[i]`; the three have the same size.
int choose_grasp(const std::vector<checkout_grasp>& grasps, const std::vector<FacePair>& faces,
                 const std::vector<bool>& usable, const UnreadGrasps& unread);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_
