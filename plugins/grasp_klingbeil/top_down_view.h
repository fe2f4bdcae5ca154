// A virtual depth camera looking straight down at the table, rendered from the
// real frame's points. Planning in it gives grasps that approach along gravity and
// close level, which an oblique head camera's own optical axis cannot give.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_TOP_DOWN_VIEW_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_TOP_DOWN_VIEW_H_

#include <vector>

#include <Eigen/Geometry>

#include "planner_config.h"
#include "planning_image.h"
#include "robust_grasps.h"

namespace checkout::grasp_klingbeil {

/// An organized cloud as a downward-looking pinhole camera would measure it.
struct TopDownView {
  int width = 0, height = 0;
  Intrinsics intrinsics;
  /// width*height depths along the virtual optical axis, +infinity = not seen.
  /// The planner reduces it to its planning image directly
  /// (make_planning_image_from_depth), so no full-size cloud is built.
  std::vector<float> depth;
  /// Virtual optical frame in the robot base frame: z = -base z (down), x = the
  /// real camera's x projected on the table plane.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  int seen_pixels = 0;  ///< pixels that received a real point

  /// The point pixel (u, row) sees, in the virtual optical frame; NaN if none.
  /// @pre 0 <= u < width, 0 <= row < height.
  Eigen::Vector3f point(int u, int row) const;
};

/// Renders the real frame's points (those within [min_range, max_range] of the
/// real camera) into a virtual camera above their median, at the real camera's
/// median range so that a pixel covers about as much of the table as before.
/// Each point lands on its nearest pixel, the nearest point winning: no pixel is
/// dilated, so silhouettes stay where they were measured. An oblique camera samples
/// the table more sparsely than a downward one; the planner's hole filling closes
/// those one-pixel gaps. What the real camera could not see (the shadow behind an
/// item) stays NaN: the planner's hole filling gives it the lower neighbour's depth.
/// @pre xyz holds width*height*3 floats in the camera optical frame; camera_pose
///   is the optical frame in the base frame (z up).
/// With `keep` (base frame) only the points inside it are rendered. Points whose
/// local surface (from their image neighbours two pixels away) is seen at more
/// than `max_view_angle_deg` from its normal are dropped (90 = none): at depth
/// edges a real sensor measures "veil" points between the item and what lies
/// behind, which from above lie beside the item where the fingers go.
/// @throws std::invalid_argument when fewer than 100 points are in range or the
///   camera's x axis is parallel to the table normal.
TopDownView render_top_down(const float* xyz, int width, int height,
                            const Eigen::Isometry3d& camera_pose, const Intrinsics& intrinsics,
                            const PlannerConfig& config, const Eigen::AlignedBox3d* keep = nullptr,
                            double max_view_angle_deg = 90);

/// Removes what the top-down view shows through gaps in a nearer surface: the
/// view is rendered from an oblique camera's points, which sample a raised
/// surface (a standing bottle's cap and shoulder) more sparsely than the view's
/// pixels in places, and being a perspective view it sees past a tall item's
/// top onto table the real camera saw beyond it, so a pixel in such a gap holds
/// the table 20 cm down (robot_sim standing soda bottle: table-high pixels
/// inside its 28 mm cap, whose false edges left no grasp from above). A pixel
/// with at least 6 of its 8 neighbours measured nearer by more than the edge
/// jump (PlanningImage::edge_jump) becomes unmeasured (NaN, source -1), for
/// densify to fill from the surface around it. @returns the pixels removed.
/// @pre image.source has one entry per pixel.
int drop_see_through(PlanningImage& image, const PlannerConfig& config);

/// Gives a contact whose outside the real camera never saw more room: the hidden
/// part of a convex item (a lying cylinder's far flank) bulges past the last seen
/// point, which the hole filling made a vertical wall. If, outward of a contact
/// along the closing axis, the pixels from within one planning pixel of it on
/// were not measured for at least config.unseen_contact_margin, that contact
/// moves outward by the margin, with spread and position following (spread at
/// most max_spread).
/// @pre `grasp` was planned in `image`, a top-down view.
void widen_toward_unseen(const PlanningImage& image, const PlannerConfig& config,
                         RobustGrasp* grasp);

/// How far the grasp's centre lies from the item's estimated centre of mass along
/// the pads' width axis (the lever of the item's weight about the closing axis,
/// which only the pads' friction holds). The item is the pixels above the
/// contacts' level connected to the stretch between the contacts, within 0.3 m;
/// each weighs its height above that level (the item's volume there if its hidden
/// lower half mirrors the seen upper one). A box's weight lies in its extent's
/// middle; a lying bottle's body outweighs its neck.
/// @pre `grasp` was planned in `image`, a top-down view.
double centre_offset(const PlanningImage& image, const RobustGrasp& grasp);

/// centre_offset() with its sign: where the item's estimated centre of mass lies
/// from the grasp's centre along the pads' width axis (grasp.rotation.col(2)).
/// @pre `grasp` was planned in `image`, a top-down view.
double weight_offset(const PlanningImage& image, const RobustGrasp& grasp);

/// Width of the item across the grasp's centre along the closing axis, at the
/// contacts' level (the surface above them, gaps of a pixel crossed), up to
/// 3 cm past each contact.
/// @pre `grasp` was planned in `image`, a top-down view.
double width_across(const PlanningImage& image, const RobustGrasp& grasp);

/// Turns the grasp about its approach axis (up to 22.5 deg, 1.5 deg steps) to the
/// closing direction across which the item is narrowest at the grasp's centre:
/// the search lines run at 45 deg steps, so a closing line may cross a lying
/// bottle or a box up to 22.5 deg off square, and flat pads then touch it at an
/// edge, which lets it turn in the hand (robot_sim soda bottle: closed at 69-70 mm
/// on a 66 mm body and rotated 7-8 deg, centred within 1 mm of its weight). Each
/// contact keeps its distance beyond the item's edge; the spread follows (at most
/// max_spread), the score stays. With `across` (a horizontal direction in the
/// image's frame; item_blobs.h long_axis()'s normal), the grasp turns to close
/// along it instead, if that is within the same 35 deg. @returns true if the
/// grasp turned.
/// @pre `grasp` was planned in `image`, a top-down view.
bool align_closing(const PlanningImage& image, const PlannerConfig& config, RobustGrasp* grasp,
                   const Eigen::Vector2d* across = nullptr);

/// Slides the grasp along the pads' width axis onto the item's estimated centre
/// of mass (weight_offset()) if the item is as wide there as under the grasp
/// (within similar_spread_tolerance): on a lying bottle the sampled pairs land
/// anywhere along the body, and a lever of a few millimetres already lets its
/// weight twist it in the pads (robot_sim: held at 0.6-4.8 mm, rotated at 2.9 mm
/// and beyond). Contacts, position move; spread, score and orientation stay.
/// @returns true if the grasp moved.
/// @pre `grasp` was planned in `image`, a top-down view.
bool slide_to_weight(const PlanningImage& image, const PlannerConfig& config, RobustGrasp* grasp);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_TOP_DOWN_VIEW_H_
