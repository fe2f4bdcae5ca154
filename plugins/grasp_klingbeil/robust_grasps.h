// Robust grasps (paper III-A.2): RANSAC-like sampling of planar-grasp pairs one
// finger pad apart, scored over the planar grasps along and beyond the pair.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ROBUST_GRASPS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ROBUST_GRASPS_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planar_grasps.h"
#include "planner_config.h"
#include "planning_image.h"
#include "work_sharing.h"

namespace checkout::grasp_klingbeil {

/// A grasp G = [p, q, s] in the camera frame, gripper frame as in plugin.h:
/// x = approach, y = closing (contact[0] -> contact[1]), z = x cross y.
struct RobustGrasp {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< p = midpoint of the contacts
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< columns x, y, z
  Eigen::Vector3d contact[2];
  double spread = 0;       ///< s = mean spread of the pair
  double grasp_depth = 0;  ///< mean grasp-depth of the pair
  double score = 0;        ///< J_G
  int angle = 0;           ///< index into the search angles
  int int_count = 0, ext_count = 0;  ///< planar grasps found in S_int, S_ext
  /// Closing axis within max_closing_tilt_deg of the table plane (true when the
  /// table normal is unknown).
  bool closing_level = true;
};

/// Counters of one sampling run.
struct SamplingStats {
  int64_t samples = 0;       ///< pairs drawn
  int64_t no_partner = 0;    ///< first grasp had no similar partner one pad away
  int64_t infeasible = 0;    ///< J_G = -inf: the slice inside the grasp exceeds delta_max or s_max
  int64_t scored = 0;        ///< pairs with a finite J_G
};

/// Samples config.iterations pairs (seeded; the result does not depend on
/// config.threads) and returns the best `max_count` distinct grasps, best first.
/// Distinct: centres at least distinct_distance apart, or closing axes at least
/// distinct_angle_deg apart. With `table_normal` (unit, camera frame; nullptr =
/// unknown) grasps whose closing axis is within max_closing_tilt_deg of the table
/// plane come first, J_G order within each group. The sampling blocks run on
/// config.threads threads and on any thread lending itself through `sharing`
/// (nullptr = none).
std::vector<RobustGrasp> find_robust_grasps(const PlanningImage& image,
                                            const std::vector<AnglePlanarGrasps>& angles,
                                            const PlannerConfig& config, int max_count,
                                            SamplingStats* stats,
                                            const Eigen::Vector3d* table_normal = nullptr,
                                            WorkSharing* sharing = nullptr);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_ROBUST_GRASPS_H_
