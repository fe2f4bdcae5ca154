// Per-pixel surface normals of the planning image (PCL integral-image estimation).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_

#include <vector>

#include "planner_config.h"
#include "planning_image.h"

namespace checkout::grasp_klingbeil {

/// Unit normals, 3 floats per pixel, turned toward the camera; NaN where PCL gives
/// none (holes, borders, next to depth edges beyond normal_max_depth_change).
/// Uses AVERAGE_DEPTH_CHANGE, the cheapest of PCL's integral-image methods, with
/// depth-dependent smoothing.
std::vector<float> estimate_normals(const PlanningImage& image, const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
