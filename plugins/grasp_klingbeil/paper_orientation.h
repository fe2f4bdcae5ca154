// The paper's grasp orientation q = h(v, u) (Klingbeil et al. 2011, III-A.2): the
// gripper approaches along the normal u of the plane the pair's four contacts span,
// its pads run along v, the line between the two planar-grasp centres.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PAPER_ORIENTATION_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PAPER_ORIENTATION_H_

#include <Eigen/Core>

namespace checkout::grasp_klingbeil {

/// Gripper frame (columns x = approach, y = closing, z = x cross y, as in plugin.h)
/// of a planar-grasp pair g_mu = (mu_i, mu_j), g_eta = (eta_i, eta_j), in the frame
/// the contacts are given in (a camera frame: +z looks into the scene).
///   u = unit normal of the least-squares plane through the four contacts, signed to
///       point into the scene (u.z >= 0: the hand comes from the camera's side);
///   v = p_eta - p_mu (p = midpoint of a planar grasp's contacts);
///   x = u; z = v made orthogonal to u; y = z cross x, signed so that y points from
///       the i contacts to the j contacts (the pads are symmetric: z flips with it).
/// When the four points are (nearly) collinear the plane is undefined; u is then
/// the mean chord crossed with v, and when that vanishes too the optical axis.
/// @pre the four contacts are finite.
Eigen::Matrix3d contact_plane_orientation(const Eigen::Vector3d& mu_i, const Eigen::Vector3d& mu_j,
                                          const Eigen::Vector3d& eta_i,
                                          const Eigen::Vector3d& eta_j);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PAPER_ORIENTATION_H_
