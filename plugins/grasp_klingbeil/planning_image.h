// The planner's working image: the input frame reduced, range-gated and densified.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNING_IMAGE_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNING_IMAGE_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "planner_config.h"

namespace checkout::grasp_klingbeil {

/// Pinhole intrinsics, u = fx x / z + cx, v = fy y / z + cy.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// An organized cloud in the camera optical frame at planning resolution.
struct PlanningImage {
  int width = 0, height = 0;
  int scale = 1;           ///< full-resolution pixels per planning pixel, per axis
  Intrinsics intrinsics;   ///< of the planning image
  std::vector<float> xyz;  ///< 3 floats per pixel, NaN where no depth
  /// Full-resolution pixel index each planning pixel's point came from, -1 where
  /// densify filled it.
  std::vector<int32_t> source;
  int full_width = 0, full_height = 0;
  /// The table plane in this image's frame, height(p) = n . p + d; d is NaN when
  /// no table is known (then edges are depth jumps only).
  std::array<float, 3> plane_n{0, 0, 0};
  float plane_d = std::numeric_limits<float>::quiet_NaN();
  float min_item_height = 0;
  /// 1 where a contact may lie (an item inside the workspace), per pixel; empty:
  /// everywhere.
  std::vector<uint8_t> item;

  bool valid(int i) const { return !std::isnan(xyz[3 * i + 2]); }
  float z(int i) const { return xyz[3 * i + 2]; }
  bool has_plane() const { return !std::isnan(plane_d); }
  /// Height of pixel i above the table (NaN without depth or plane).
  float height_above_table(int i) const {
    const float* p = &xyz[3 * i];
    return plane_n[0] * p[0] + plane_n[1] * p[1] + plane_n[2] * p[2] + plane_d;
  }
  bool contact_allowed(int i) const { return item.empty() || item[i] != 0; }
  /// Depth jump above which two neighbours lie on different surfaces.
  static float edge_jump(const PlannerConfig& c, float z) {
    return static_cast<float>(c.edge_jump_per_m) * z;
  }
  /// True if pixel `far` lies beyond an occluding edge of pixel `near`: deeper by
  /// more than the edge jump, or, with a table plane, `near` on an item (at least
  /// min_item_height up) and `far` deeper on the table (below half of that), so
  /// that a thin item's outline is an edge whatever its range.
  bool edge_between(const PlannerConfig& c, int near, int far) const {
    const float zn = z(near), zf = z(far);
    if (!(zf > zn)) return false;  // NaN compares false
    if (zf - zn > edge_jump(c, zn)) return true;
    return has_plane() && height_above_table(near) >= min_item_height &&
           height_above_table(far) < 0.5f * min_item_height;
  }
};

/// Reduces a full-resolution frame by config.downsample, keeping the nearest valid
/// point of each block, and drops points outside [min_range, max_range].
/// @pre xyz holds width*height*3 floats; intrinsics fx, fy > 0.
/// @throws std::invalid_argument when no pixel has valid depth in range.
PlanningImage make_planning_image(const float* xyz, int width, int height,
                                  const Intrinsics& intrinsics, const PlannerConfig& config);

/// The same for a depth image (depth along the optical axis per pixel, not
/// finite = none), each pixel's point taken as x = (u - cx) / fx * z,
/// y = (v - cy) / fy * z: the top-down view's, without building its full cloud.
/// @pre depth holds width*height floats; intrinsics fx, fy > 0.
/// @throws std::invalid_argument when no pixel has valid depth in range.
PlanningImage make_planning_image_from_depth(const float* depth, int width, int height,
                                             const Intrinsics& intrinsics,
                                             const PlannerConfig& config);

/// Fills holes up to config.max_hole_px long, row-wise then column-wise. A hole
/// whose two ends lie on one surface is interpolated; one whose ends straddle a
/// depth edge is filled with the farther end's depth (it is the sensor's shadow of
/// the background), so no surface is invented across an object edge.
/// @returns the number of filled pixels.
int densify(PlanningImage& image, const PlannerConfig& config);

/// Outward normals of occluding edges, 2 floats (x, y in the camera frame, unit,
/// perpendicular to the optical axis) per pixel, NaN elsewhere. An occluding-edge
/// pixel has a neighbour (of 8) deeper by more than the edge jump; its normal
/// points toward the mean of those neighbours, i.e. across the silhouette.
std::vector<float> occluding_edge_normals(const PlanningImage& image, const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNING_IMAGE_H_
