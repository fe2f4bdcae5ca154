// Per-pixel surface normals of the planning image (integral-image estimation, as PCL's).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_

#include <vector>

#include "planner_config.h"
#include "planning_image.h"

namespace checkout::grasp_klingbeil {

/// Unit normals, 3 floats per pixel, turned toward the camera; NaN where none is
/// estimated (holes, within normal_smoothing_size of the border, next to depth edges
/// beyond normal_max_depth_change). The same computation as PCL 1.13's
/// IntegralImageNormalEstimation with AVERAGE_DEPTH_CHANGE (the cheapest of its
/// methods), depth-dependent smoothing and the default border policy, without
/// copying the image into a PCL cloud (and without linking pcl_features):
/// the window is min(distance to the nearest depth change, smoothing size + z/10)
/// pixels; the normal is the cross product of the lateral steps between points a
/// quarter window apart with the differences of half-window mean depths.
std::vector<float> estimate_normals(const PlanningImage& image, const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
