// The parallel gripper as three boxes (two fingers, palm) and their check against
// the scene's measured points.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRIPPER_COLLISION_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRIPPER_COLLISION_H_

#include <array>

#include <Eigen/Core>

#include "planner_config.h"
#include "planning_image.h"
#include "robust_grasps.h"

namespace checkout::grasp_klingbeil {

/// An oriented box: points p with |R^T (p - centre)| <= half_extent per axis.
struct Box {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half_extent = Eigen::Vector3d::Zero();
};

/// Gripper frame boxes of `grasp` in the camera frame, in this order: finger at
/// contact[0], finger at contact[1], palm. The fingers stand finger_clearance
/// outside the contacts (at most max_opening / 2 from the grasp's centre), reach tip_overshoot past
/// them and max_grasp_depth back to the palm face; with check_approach_path they are swept back to
/// the pre-grasp.
std::array<Box, 3> gripper_boxes(const RobustGrasp& grasp, const PlannerConfig& config);

/// The boxes the unseen space is counted against: gripper_boxes() with each
/// finger shortened by unseen_tip_allowance at its tip (the palm as it is).
std::array<Box, 3> unseen_boxes(const RobustGrasp& grasp, const PlannerConfig& config);

/// The full-resolution measured cloud the boxes are checked against.
struct SceneCloud {
  const float* xyz = nullptr;
  int width = 0, height = 0;
  Intrinsics intrinsics;
};

/// Number of scene points inside each box (only pixels whose rays can meet the box
/// are visited).
std::array<int, 3> count_points_in_boxes(const std::array<Box, 3>& boxes, const SceneCloud& scene);

/// Whether a squared or slid grasp, whose boxes hold `after` unseen points (one
/// count per box, as count_points_in_boxes), reaches further into the unseen
/// space than the grasp before the move (`before`): a box clear of it before
/// (under collision_min_points) must stay clear; one already in it may hold up
/// to unseen_move_tolerance as a share more points.
bool reaches_further_into_unseen(const std::array<int, 3>& before, const std::array<int, 3>& after,
                                 const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRIPPER_COLLISION_H_
