// Ground truth for judging grasps on real scenes: which pixels are objects.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SCENE_CHECK_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SCENE_CHECK_H_

#include <vector>

#include "frame_io.h"
#include "planner.h"

namespace checkout::grasp_klingbeil {

/// Per full-resolution pixel: -1 no depth, 0 support surface (table, floor, wall),
/// k > 0 object k.
struct SceneTruth {
  std::vector<int> object;
  /// true: from the mOSD label field (object = label / 10 for labels >= 20, 1-9 =
  /// table); false: from plane segmentation (every large plane is support, the
  /// rest is object 1, so "same object" cannot be judged).
  bool from_labels = false;
};

/// Labels when the frame has them, else planes holding at least 10 % of the points
/// (up to four, 1.5 cm threshold, PCL RANSAC) are support and the rest object.
SceneTruth scene_truth(const LoadedFrame& frame);

/// Where a grasp's two contact pixels land.
struct GraspCheck {
  int object[2] = {-1, -1};
  bool on_object = false;    ///< both contacts on objects
  bool same_object = false;  ///< both on the same object
};

/// Looks up each contact pixel (rounded; when that pixel has no depth, the first
/// pixel with depth on the way toward the other contact, within 12 px).
GraspCheck check_grasp(const SceneTruth& truth, const LoadedFrame& frame, const Grasp& grasp);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SCENE_CHECK_H_
