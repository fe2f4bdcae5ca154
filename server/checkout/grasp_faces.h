// Which pair of an item's faces a grasp closes on, as far as a depth frame and the
// grasp itself tell: no item identities, no simulator truth. The runner keeps the
// pairs already tried on an unread item so that the next grasp can take another
// (issue 11, item 1: the pads hid the label; the same faces would hide it again).
#ifndef CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_
#define CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_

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
  /// With a long axis: the outline's length along it (its raised points in a strip
  /// as wide as the outline, up to the first gap of 4-8 mm), and how far the grasp
  /// is from the middle of that length, 0 = the middle, 1 = an end.
  double length_m = 0;
  double end_share = 0;
};

/// The face pair `g` closes on. The long axis comes from the raised points of the
/// blob under the grasp's contact midpoint (pixels), within `radius_m` of it
/// (an item in clutter: its neighbours in one blob lie farther off); an outline
/// less than 1.5 times as long as wide has no long axis (kUnknown).
/// @pre `blobs` come from check_table on `frame`.
FacePair face_pair_of(const checkout_grasp& g, const checkout_depth_frame& frame,
                      const std::vector<TableBlob>& blobs, double radius_m = 0.08);

/// Whether `f` suits the regrasp of an unread item near one end of its long axis,
/// so that the pads leave the middle of the body free (a tube's label runs along
/// its axis there): across a long outline (>= 9 cm), >= 0.6 of the half-length
/// off its middle, a thin item (<= 32 mm between the pads: a tube, a carton on
/// its side; on the 45-56 mm bottles the work seeds showed no gain, and a partial
/// view of the glue's label was misread), `last_tried` (the item's last unread
/// pair) not already near an end, and the item's weight `weight_n` (as the wrist
/// felt it) times the lever at most 0.07 N m, a third of what a pad's line contact
/// on a cylinder resists in robot_sim (2 x 2.6 mm x 40 N): a 190 g scrub tube
/// held 40 mm off its middle slipped in the present. `weight_n` <= 0 (unknown): false.
bool suits_an_end_regrasp(const FacePair& f, const FacePair& last_tried, double weight_n);

/// Same pair: widths within `tolerance_m` and the same axis (either unknown
/// counts as the same).
bool same_face_pair(const FacePair& a, const FacePair& b, double tolerance_m);

nlohmann::json to_json(const FacePair& f);

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_GRASP_FACES_H_
