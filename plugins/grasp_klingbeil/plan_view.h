// One view's share of a plan (planner.h): the paper's III-A steps on one
// organized image, from densify to the gripper's collision boxes. The planner
// runs it for the camera's view and the rendered top-down view, at once on two
// threads, and merges what they found.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLAN_VIEW_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLAN_VIEW_H_

#include <chrono>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "planner.h"
#include "search_lines.h"
#include "support_plane.h"
#include "work_sharing.h"

namespace checkout::grasp_klingbeil {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Where contacts may lie. Base frame = the frame the views' poses are given in
/// (the robot base, or the table frame when the table was found in the frame).
struct ItemRegion {
  bool plane = false;  // base z = 0 is the table
  // The table in the base frame, for the thin-item edge rule only: with a
  // given pose the base frame's z = 0 need not be the table, so it is found
  // in the frame. Unset: no table known (edges are depth jumps only).
  std::optional<Plane> table;
  std::vector<Eigen::Vector2d> hull;  // the table's extent, base xy (used without a box)
  std::vector<Plane> walls;           // output frame
  std::vector<double> box;            // output frame, empty = none
  Eigen::Isometry3d output_from_base = Eigen::Isometry3d::Identity();
  bool active() const { return plane || !box.empty(); }
};

/// One organized cloud to plan in, with its optical frame in the base frame.
struct ViewInput {
  const float* xyz;    // organized cloud, or null and then
  const float* depth;  // a depth image (the top-down view's)
  int width, height;
  Intrinsics intrinsics;
  Eigen::Isometry3d pose;
  bool pose_known;
  int max_hole_px;
  double desired_grasp_depth;
  GraspView view;
  int threads;
  bool collision_free_first;
  bool open_wider;  // try wider openings for colliding grasps (real frames, top-down)
};

/// What planning in one view found, merged into the plan's report afterwards
/// (views may run at the same time).
struct ViewResult {
  std::vector<Grasp> grasps;
  PlanReport report;
  double wall_ms = 0;
};

/// Plans in one view: densify, item marks, normals, planar grasps per search
/// angle (as jobs of `sharing`), robust grasps (from above, an isolated item
/// with none is searched again up to edge_fit_max_outer_spread, each grasp over
/// max_spread kept only if fitted between the item's edge lines), then the
/// collision boxes of up to the candidates the ranking needs. `frame` is the
/// input frame (its camera pose places contacts in its pixels); `lines_cache`
/// keeps search lines per image size between plans.
ViewResult plan_view(const ViewInput& in, const DepthFrameView& frame, const ItemRegion& region,
                     const PlannerConfig& config,
                     std::map<std::pair<int, int>, std::vector<SearchLines>>& lines_cache,
                     WorkSharing& sharing);

/// Adds one view's stage times and counts to the plan's report.
void merge(const PlanReport& view, PlanReport* out);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLAN_VIEW_H_
