// The items a top-down view sees, as blobs of raised pixels, and which of them
// stand clear of every other: a grasp may be squared and slid onto its item's
// weight (align_closing(), slide_to_weight()) only where no neighbour can be in
// the way of the moved fingers.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ITEM_BLOBS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ITEM_BLOBS_H_

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "planner_config.h"
#include "planning_image.h"
#include "robust_grasps.h"

namespace checkout::grasp_klingbeil {

/// Blobs of a planning image's raised pixels (at least config.min_item_height
/// above its table plane), 8-connected. Blobs covering less than
/// config.min_blob_area of the table are sensor specks: they neither count nor
/// stand near anything.
struct ItemBlobs {
  /// False when the image has no table plane: nothing is known of the items.
  bool known = false;
  /// Per pixel: 0 = no blob, else the blob's number (1..count).
  std::vector<int32_t> label;
  int count = 0;
  /// Per blob number (index 0 unused): no pixel of another blob lies within
  /// config.move_clearance of it.
  std::vector<uint8_t> isolated;
  /// Per blob number: pixel count and the sums of x, y, xx, yy, xy of its
  /// points (the image's frame), for its principal axes.
  std::vector<std::array<double, 6>> moments;

  /// The view holds exactly one item.
  bool lone() const { return known && count == 1; }
};

/// @pre the image was densified; its table plane (plane_n, plane_d) is set or
///   NaN.
ItemBlobs find_item_blobs(const PlanningImage& image, const PlannerConfig& config);

/// The blob the grasp closes on: the most frequent blob on the stretch between
/// its contacts (0 if none).
/// @pre `grasp` was planned in `image`, the image `blobs` were found in.
int blob_under(const ItemBlobs& blobs, const PlanningImage& image, const RobustGrasp& grasp);

/// The long axis of blob `label` (unit, in the image's x-y plane) if the blob
/// is elongated: the square root of the ratio of its second moments along its
/// principal axes is at least config.long_item_axis_ratio (a lying 66 mm soda
/// bottle seen from above: 2.6-4.5; a 95 x 80 mm box 1.2). A lying cylinder is
/// held when closed square to this axis: across the visible part only (its far
/// flank is in the camera's shadow) the narrowest closing is up to ~13 deg off.
/// @pre 1 <= label <= blobs.count.
std::optional<Eigen::Vector2d> long_axis(const ItemBlobs& blobs, int label,
                                         const PlannerConfig& config);

/// Whether the grasp closes on a blob clear of all others (ItemBlobs::isolated);
/// with config.move_clearance 0 every grasp does (no condition).
bool on_isolated_item(const ItemBlobs& blobs, const PlanningImage& image, const RobustGrasp& grasp,
                      const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ITEM_BLOBS_H_
