// Planar grasps (paper III-A.1): finger contact pairs down each search line.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANAR_GRASPS_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANAR_GRASPS_H_

#include <array>
#include <cstdint>
#include <vector>

#include "planner_config.h"
#include "planning_image.h"
#include "search_lines.h"

namespace checkout::grasp_klingbeil {

/// g = [z_i, z_j, n_i, n_j, grasp-depth, spread] between pixels i and j of a line.
/// The planar approach is the camera's optical axis (+z, the depth map's axis).
struct PlanarGrasp {
  int32_t line = 0;
  int32_t ki = 0, kj = 0;           ///< indices of the contacts along the line, ki < kj
  int32_t pi = 0, pj = 0;           ///< their planning-image pixel indices
  std::array<float, 3> ci{}, cj{};  ///< the contact points (camera frame)
  float depth = 0;                  ///< grasp-depth delta (see README: max contact z - min slice z)
  float spread = 0;                 ///< s: contact distance perpendicular to the approach
  float score = 0;                  ///< J_g = theta . f
};

/// Every planar grasp of one search angle (the best pair per first contact),
/// ordered by line then ki, with a per-line index and the top-k by score.
struct AnglePlanarGrasps {
  const SearchLines* lines = nullptr;
  std::vector<PlanarGrasp> grasps;
  std::vector<int32_t> line_begin;  ///< grasps of line l: [line_begin[l], line_begin[l+1])
  std::vector<int32_t> top;         ///< indices of the planar_top_k best, best first
  int64_t pairs_evaluated = 0;
};

/// Scans every line of `lines` for planar grasps. A contact is a pixel whose
/// normal faces away from the other contact (alignment >= min_normal_alignment).
/// At an occluding edge (the last pixel of a surface before a depth jump to the
/// background) the normal is the silhouette's (`edge_normals`, see
/// occluding_edge_normals) and the finger slides down the hidden side to
/// desired_grasp_depth below the slice's top, stopping short of the surface
/// beside it.
AnglePlanarGrasps find_planar_grasps(const PlanningImage& image, const std::vector<float>& normals,
                                     const std::vector<float>& edge_normals,
                                     const SearchLines& lines, const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANAR_GRASPS_H_
