// Per-pixel surface normals of the planning image (integral-image estimation, as PCL's).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_

#include <cstdint>
#include <vector>

#include "planner_config.h"
#include "planning_image.h"
#include "work_sharing.h"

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
/// With `skip` (one byte per pixel), pixels where it is non-zero get NaN without
/// being estimated: the planner passes the pixels whose normal it never reads
/// (no contact allowed there, or an occluding edge's normal stands in).
/// With `sharing`, bands of rows are jobs of its parallel_for on `threads`
/// threads (the normals are the same).
/// @pre skip is null or holds image.width * image.height bytes.
std::vector<float> estimate_normals(const PlanningImage& image, const PlannerConfig& config,
                                    const std::vector<uint8_t>* skip = nullptr,
                                    WorkSharing* sharing = nullptr, int threads = 1);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SURFACE_NORMALS_H_
