// The whole grasp planner of Klingbeil et al. 2011, III-A: densify, normals,
// planar grasps per angle (in parallel), robust grasps, collision check, pre-grasp.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_H_

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planner_config.h"
#include "planning_image.h"
#include "search_lines.h"
#include "support_plane.h"

namespace checkout::grasp_klingbeil {

/// One organized depth frame (borrowed buffers).
struct DepthFrameView {
  int width = 0, height = 0;
  const float* xyz = nullptr;  ///< width*height*3, camera optical frame, NaN = no depth
  Intrinsics intrinsics;
  /// Camera optical frame in the robot base frame (z up = table normal); identity
  /// for files, which means "unknown": the table is then looked for in the frame
  /// (config.support_plane) and grasps are reported in the camera frame.
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
};

/// The depth image a grasp was planned in.
enum class GraspView {
  kCamera,   ///< the input frame: approach along the camera's optical axis (the paper)
  kTopDown,  ///< a virtual downward camera rendered from it: approach along gravity
};

/// A returned grasp, in the robot base frame (gripper frame as in plugin.h).
struct Grasp {
  Eigen::Vector3d position;        ///< midpoint of the contacts
  Eigen::Quaterniond orientation;  ///< gripper frame: x approach, y closing
  Eigen::Vector3d approach, closing;
  double spread = 0, grasp_depth = 0, score = 0;
  std::array<Eigen::Vector3d, 2> contact;
  std::array<std::array<double, 2>, 2> contact_px{};  ///< (u, v) in the input image
  Eigen::Vector3d pregrasp;
  bool collision_free = false;
  std::array<int, 3> points_in_boxes{};  ///< scene points in finger 0, finger 1, palm
  double search_angle_deg = 0;
  /// Closing axis within max_closing_tilt_deg of the table plane (always true
  /// when the camera pose is unknown, i.e. identity).
  bool closing_level = true;
  GraspView view = GraspView::kCamera;
  /// Top-down view only: distance from the grasp centre to the middle of the item
  /// along the pads' width axis (centre_offset()); 0 in the camera view.
  double centre_offset = 0;
  /// Top-down view only: points of the unseen space (unseen_space(): what the real
  /// camera could not see, e.g. a neighbour's shadow) in finger 0, finger 1, palm;
  /// clear_of_unseen = collision-free and every box under collision_min_points
  /// of them. Counted for collision-free grasps only; the camera view and
  /// colliding grasps keep {0, 0, 0} and false.
  std::array<int, 3> points_in_unseen{};
  bool clear_of_unseen = false;
};

/// Wall time of each stage of the last plan, milliseconds.
struct StageTimes {
  double plane_ms = 0;    ///< support-plane RANSAC (without a pose; with one, for edges)
  double render_ms = 0;   ///< rendering the top-down view
  double prepare_ms = 0;  ///< downsample + range gate
  double densify_ms = 0;  ///< hole filling + item mask
  double normals_ms = 0;
  double planar_ms = 0;  ///< all angles (in parallel when threads > 1)
  double robust_ms = 0;
  double collision_ms = 0;
  /// Wall time of each view (they run at once with threads >= 2; the stage times
  /// above are sums over both views).
  double camera_view_ms = 0, top_down_view_ms = 0;
  double total_ms = 0;
  /// Process CPU time of the whole plan: equals total_ms on an idle machine with
  /// one thread; on a busy one it is the work the plan itself did.
  double cpu_ms = 0;
};

/// What the last plan did besides its grasps.
struct PlanReport {
  StageTimes times;
  int filled_pixels = 0;  ///< summed over the views planned in
  /// Top-down pixels that showed what lies under a nearer surface through a
  /// gap in it (drop_see_through()), removed before the hole filling.
  int see_through_pixels = 0;
  int valid_pixels = 0;
  int top_down_pixels = 0;  ///< pixels of the top-down view that a real point reached
  int top_down_width = 0, top_down_height = 0;  ///< the top-down view's size (0 = none)
  /// Angle-search and sampling jobs of one view run by the other view's thread
  /// once that was done (threads >= 2, both views).
  int lent_jobs = 0;
  int item_pixels = 0;  ///< planning pixels a contact may lie on (with a table or workspace)
  /// The table looked for in the frame; pose unknown: plane_estimated = it was
  /// found and planned with, as if it gave the pose.
  SupportPlane support;
  bool plane_estimated = false;
  /// With a given pose: the table was found in the frame, level in the base
  /// frame, and used for the thin-item edge rule only (support is filled).
  bool plane_for_edges = false;
  /// The workspace's outline in the camera frame, as segments (empty: none).
  std::vector<std::array<Eigen::Vector3d, 2>> workspace_outline;
  /// Every returned grasp collides with the scene by the gripper model.
  bool all_colliding = false;
  /// Planar grasps found per search angle, summed by index over the views
  /// (their angle sets may differ: top_down_search_angles_deg).
  std::vector<int64_t> planar_per_angle;
  int64_t pairs_evaluated = 0;
  int64_t samples = 0, no_partner = 0, infeasible = 0, scored = 0;
  int grasps = 0, colliding = 0;
  /// The paper's claim, measured: of the top_n distinct grasps by J_G alone (before
  /// any collision ranking), how many the gripper boxes find collision-free.
  int claim_checked = 0, claim_free = 0;
  int collision_checks = 0;
  /// Top-down grasps whose colliding finger became free when opened wider.
  int opened_wider = 0;
  /// Top-down grasps turned square to the item (align_closing()) or slid onto its
  /// weight (slide_to_weight()), or both.
  int squared_or_slid = 0;
  /// Squared or slid grasps not kept: a box would have reached further into the
  /// unseen space than before the move.
  int moves_into_unseen = 0;
  /// Top-down grasps not squared or slid: their item has a neighbour within
  /// move_clearance (or no table is known to tell).
  int moves_near_others = 0;
  /// Top-down grasps squared and centred between their item's measured edges
  /// (fit_between_edges()) ...
  int fitted_to_edges = 0;
  /// ... and fits not kept: the fitted hand's boxes held points, or reached
  /// further into the unseen space (also counted in moves_into_unseen).
  int fits_refused = 0;
  /// Top-down views of an isolated item with no grasp under max_spread whose
  /// planar search ran again up to edge_fit_max_outer_spread ...
  int wide_searches = 0;
  /// ... and the grasps wider than max_spread it gave that were fitted between
  /// the item's edge lines (also counted in fitted_to_edges); the others were
  /// dropped (counted in fits_refused).
  int wide_fitted = 0;
  /// The top-down view held one item only (lone_item_search_angles_deg used).
  bool lone_item = false;
  /// Top-down grasps checked whose boxes are clear of the unseen space.
  int clear_of_unseen = 0;
};

/// Plans grasps; holds its configuration and nothing of earlier frames.
class Planner {
 public:
  /// @throws std::invalid_argument if config is out of range.
  explicit Planner(PlannerConfig config);

  /// Grasps best first, at most config.top_n.
  /// @throws std::invalid_argument for a frame that is malformed (size, NULL
  ///   buffer, intrinsics) or has no valid depth.
  std::vector<Grasp> plan(const DepthFrameView& frame);

  const PlannerConfig& config() const { return config_; }
  const PlanReport& last_report() const { return report_; }
  /// last_report as a JSON object: {"timings_ms": {...}, "counts": {...},
  /// "support_plane": {...}, "workspace_outline_camera": [...], "all_colliding"}.
  std::string last_report_json() const;

 private:
  PlannerConfig config_;
  PlanReport report_;
  // Search lines depend only on the image size: kept across frames of one size.
  // One cache per view (camera, top-down): the views may run at once.
  std::array<std::map<std::pair<int, int>, std::vector<SearchLines>>, 2> lines_;
};

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_H_
