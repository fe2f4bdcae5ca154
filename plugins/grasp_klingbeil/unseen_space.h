// What the real camera could not see, as points the gripper boxes can hit: the
// space in an item's shadow may hold a neighbour (or the item's own far flank).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_UNSEEN_SPACE_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_UNSEEN_SPACE_H_

#include <vector>

#include <Eigen/Core>

#include "planning_image.h"

namespace checkout::grasp_klingbeil {

/// The planning image's points with each pixel the real camera never measured
/// (filled by densify, or empty) raised to the highest point on its ray that the
/// real camera could not have seen, if that lies more than `margin` above what
/// the pixel holds; measured pixels keep their points. A point is unseen when the
/// segment from it to the real camera passes under a measured surface: the top
/// of that unseen column is the camera's ray grazing the nearest occluder toward
/// the camera, continued past it (a shadow sweep along the epipolar lines, i.e.
/// the image lines toward the real camera's projection). The unseen space ends at
/// what the pixel holds (a densify fill is the table beside the shadow) or, empty,
/// at the table plane if one is known. So a box standing in a shadow holds points
/// wherever something the camera could not see might stand: the gripper boxes
/// counted against these points are clear of everything that might be there.
/// Computed in one pass over the image (each pixel once).
/// @param camera the real camera's optical centre in the image's frame.
/// @pre image.source has one entry per pixel.
std::vector<float> unseen_space(const PlanningImage& image, const Eigen::Vector3d& camera,
                                double margin);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_UNSEEN_SPACE_H_
