// What the colour camera could see of a held item's barcode (simulator truth):
// the experiments' way to tell a label the reader missed from one the hand or the
// item's pose kept out of view (issue 11, item 6: experiments that say why).
#ifndef CHECKOUT_ROBOT_SIM_LABEL_TRUTH_H_
#define CHECKOUT_ROBOT_SIM_LABEL_TRUTH_H_

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "depth_camera.h"
#include "ray_caster.h"

namespace checkout::robot_sim {

/// The barcode symbol of one item as one camera sees it.
struct LabelSight {
  bool labelled = false;  ///< the item has a label among `prims`
  /// The best row across the bars: the share of its samples (every 5 modules,
  /// end to end) that the camera sees unoccluded, inside the frame and facing it
  /// within kMaxFacingDeg. 1 = a scan line crosses the whole symbol.
  double best_row = 0;
  /// Image size of one module in the middle of that row, pixels (0 when hidden).
  double px_per_module = 0;
  /// Angle between the label's normal and the ray to the camera there.
  double facing_deg = 180;
  /// What hides most of the best row's unseen samples: "pad", "palm", "the item
  /// itself" (facing away, round its curve), "another item", "grazing",
  /// "outside the frame"; empty when the whole row is seen.
  std::string hidden_by;
};

/// Beyond this the bars are too foreshortened for a reader (and for the share).
inline constexpr double kMaxFacingDeg = 70;

/// How the camera at `camera` (optical frame: x right, y down, z forward) with
/// intrinsics `k` sees the label of item `item` among `prims` (primitives_of a
/// world: what is nearer occludes, as in the rendered image).
LabelSight label_sight(const std::vector<Primitive>& prims, int item,
                       const Eigen::Isometry3d& camera, const Pinhole& k);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_LABEL_TRUTH_H_
