// Fitting a top-down grasp between its item's measured edges where the hand
// opens hardly wider than the item: the pads then clear the item's edges by a
// few millimetres only, and a grasp a few millimetres off the item's middle
// along the closing axis, or a few degrees off square to its sides, puts a pad
// on the item's top on the way down.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_EDGE_FIT_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_EDGE_FIT_H_

#include <array>

#include <Eigen/Core>

#include "item_blobs.h"
#include "planner_config.h"
#include "planning_image.h"
#include "robust_grasps.h"

namespace checkout::grasp_klingbeil {

/// Where the item reaches along `closing` from the grasp's centre, over the
/// pads' width (within config.pad_width / 2 of the grasp's centre along the
/// pads' axis, horizontal and square to `closing`): the nearest and farthest
/// signed distances (lo < 0 < hi when the item lies on both sides) of the
/// measured or filled pixels higher than the fingertips (the lower contact plus
/// config.tip_overshoot), within config.max_opening / 2 + config.finger_thickness
/// + 1 cm of the centre, and of blob `label` where `blobs` is known and `label`
/// > 0. What the open hand must clear on its way down. {0, 0} if no such pixel.
/// @pre `grasp` was planned in `image`, a top-down view (approach along the
///   view's optical axis); `closing` is a horizontal unit vector of that view.
std::array<double, 2> extent_across_pads(const PlanningImage& image, const ItemBlobs& blobs,
                                         int label, const RobustGrasp& grasp,
                                         const Eigen::Vector3d& closing,
                                         const PlannerConfig& config);

/// The item's edge lines across the pads: the strip of extent_across_pads()
/// cut into slices one planning pixel wide (the pixel's size at the grasp's
/// depth) along the pads' axis, each slice's nearest and farthest signed
/// distance along `closing`, and of each side the median over the slices.
/// A straight side lies on its line; the few pixels a depth sensor's scatter
/// puts outside it (robot_sim's Band-Aid box lying with its 80 mm side toward
/// the camera: its near face's points up to 4 mm out, a pixel of hole filling
/// on its far edge; 84-88 mm between the outermost pixels) move only the
/// slices they lie in. Falls back to extent_across_pads() with fewer than 3
/// slices holding pixels. {0, 0} if no such pixel.
/// @pre as extent_across_pads().
std::array<double, 2> edge_lines_across_pads(const PlanningImage& image, const ItemBlobs& blobs,
                                             int label, const RobustGrasp& grasp,
                                             const Eigen::Vector3d& closing,
                                             const PlannerConfig& config);

/// How fit_between_edges() measures the item's edges over the pads' strip.
enum class EdgeMeasure {
  kOutermost,  ///< extent_across_pads(): what the open hand must clear
  kEdgeLines,  ///< edge_lines_across_pads(): where the item's sides are
};

/// Squares a top-down grasp to its item's sides and centres it between the
/// item's measured edges, if its hand cannot open config.edge_fit_clearance
/// past both contacts (spread + 2 edge_fit_clearance > max_opening; 0 = never):
/// turned about its approach by up to config.edge_fit_max_turn_deg (0.5 deg
/// steps) to where the item's pixels higher than the fingertips are narrowest
/// along the closing axis (for a box, square to its sides; the whole item
/// decides, not the pads' strip, whose width changes too little with the
/// angle), then moved along the closing axis to the middle of
/// extent_across_pads(), the contacts on the measured edges at their own
/// levels, the spread their distance. Robot_sim's Band-Aid box lying flat is
/// 80 mm across and the pads open to at most 90 mm: 5 mm per side where the
/// grasp is centred and square (work seed 1: blocked grasps 3.7-10 mm off
/// the middle, 1.6-16 deg off square). Orientation of the pads' axis,
/// grasp depth and score follow or stay.
/// @returns true if the grasp changed (turned 0.25 deg or more, or its centre
///   or spread moved 0.5 mm or more), false and `grasp` unchanged otherwise,
///   or if the item is not seen on both sides of the centre over the pads, or
///   its top is not level out to both edges (near each, nothing stands within
///   config.edge_fit_max_drop of the strip's highest point: a lying cylinder
///   seen from 47 deg, whose far edge is its silhouette), or the hand fully open
///   (config.max_opening) would stand less than config.edge_fit_min_room outside the fitted
///   contacts. Not max_spread: s_max keeps room to open around an item the planner does not centre,
///   and the measured edges are a depth sensor's outermost points (robot_sim's
///   80 mm box measured 82-88 mm across).
/// With `measure` = EdgeMeasure::kEdgeLines the contacts go on the item's edge
/// lines (edge_lines_across_pads()) instead, and the room is what the open
/// hand leaves outside them (plan_view's wide search, edge_fit_max_outer_spread:
/// robot_sim's 80 mm box, 84-88 mm between outermost pixels, 83-84.5 mm
/// between its edge lines, the sensor's lateral scatter widening both).
/// @pre as extent_across_pads().
bool fit_between_edges(const PlanningImage& image, const ItemBlobs& blobs, int label,
                       const PlannerConfig& config, RobustGrasp* grasp,
                       EdgeMeasure measure = EdgeMeasure::kOutermost);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_EDGE_FIT_H_
