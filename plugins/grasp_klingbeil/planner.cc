#include "planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "plan_view.h"
#include "ranking.h"
#include "top_down_view.h"
#include "work_sharing.h"

namespace checkout::grasp_klingbeil {
namespace {

void check_frame(const DepthFrameView& f) {
  if (f.width <= 0 || f.height <= 0) throw std::invalid_argument("depth frame has zero size");
  if (f.width > 10000 || f.height > 10000)
    throw std::invalid_argument("depth frame larger than 10000 px");
  if (!f.xyz) throw std::invalid_argument("depth frame has no xyz buffer");
  const Intrinsics& k = f.intrinsics;
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw std::invalid_argument("depth frame intrinsics need fx, fy > 0 and finite cx, cy");
}

void transform_grasp(const Eigen::Isometry3d& T, Grasp* g) {
  g->position = T * g->position;
  g->orientation = Eigen::Quaterniond(T.linear() * g->orientation.toRotationMatrix()).normalized();
  g->approach = T.linear() * g->approach;
  g->closing = T.linear() * g->closing;
  for (auto& p : g->contact) p = T * p;
  g->pregrasp = T * g->pregrasp;
}

// The 12 edges of an axis-aligned box given as [min xyz, max xyz].
std::vector<std::array<Eigen::Vector3d, 2>> box_edges(const std::vector<double>& b,
                                                      const Eigen::Isometry3d& T) {
  std::vector<std::array<Eigen::Vector3d, 2>> out;
  auto corner = [&](int k) {
    return T * Eigen::Vector3d(b[(k & 1) ? 3 : 0], b[(k & 2) ? 4 : 1], b[(k & 4) ? 5 : 2]);
  };
  for (int k = 0; k < 8; ++k)
    for (int bit : {1, 2, 4})
      if (!(k & bit)) out.push_back({corner(k), corner(k | bit)});
  return out;
}

}  // namespace

Planner::Planner(PlannerConfig config) : config_(std::move(config)) { validate(config_); }

std::vector<Grasp> Planner::plan(const DepthFrameView& frame) {
  check_frame(frame);
  report_ = PlanReport{};
  const PlannerConfig& c = config_;
  const auto t_start = Clock::now();
  const std::clock_t cpu_start = std::clock();

  // An identity pose is a frame from a file, whose base frame is unknown: the
  // table is looked for in the frame; found, it stands in for the base frame.
  const bool pose_given = !frame.camera_pose.matrix().isIdentity(1e-12);
  DepthFrameView planning = frame;
  ItemRegion region;
  region.box = c.workspace;
  if (!pose_given && c.support_plane == "auto") {
    const auto t = Clock::now();
    report_.support = find_support_plane(frame.xyz, frame.width, frame.height, c);
    report_.times.plane_ms = ms_since(t);
    if (report_.support.found) {
      report_.plane_estimated = true;
      planning.camera_pose = table_frame_from_camera(report_.support);
      region.plane = true;
      region.hull = report_.support.hull;
      region.walls = report_.support.walls;
      region.output_from_base = planning.camera_pose.inverse();
      region.table = Plane{};  // the table frame's z = 0
    }
  } else if (pose_given && c.support_plane == "auto") {
    // The pose gives gravity but not where the table is. Found in the frame,
    // the table makes a thin item's outline an edge (PlanningImage::edge_between):
    // a 12 mm carton 0.9 m away steps 12 mm in depth, under edge_jump_per_m * z.
    const auto t = Clock::now();
    report_.support = find_support_plane(frame.xyz, frame.width, frame.height, c, true);
    report_.times.plane_ms = ms_since(t);
    if (report_.support.found) {
      const Plane& pc = report_.support.plane;
      Plane pb;
      pb.normal = frame.camera_pose.linear() * pc.normal;
      pb.offset = pc.offset - pb.normal.dot(frame.camera_pose.translation());
      if (pb.normal.z() >= std::cos(c.max_table_tilt_deg * std::numbers::pi / 180.0)) {
        region.table = pb;
        report_.plane_for_edges = true;
      } else {
        report_.support.note += std::string(report_.support.note.empty() ? "" : "; ") +
                                "the plane found is not level in the base frame: not used";
      }
    }
  }
  const bool pose_known = pose_given || report_.plane_estimated;
  const Eigen::Isometry3d camera_from_base = planning.camera_pose.inverse();
  if (!region.box.empty()) {
    report_.workspace_outline =
        box_edges(region.box, pose_given ? camera_from_base : Eigen::Isometry3d::Identity());
  } else if (region.plane) {
    const auto& h = region.hull;
    for (size_t i = 0; i < h.size(); ++i) {
      const Eigen::Vector2d& a = h[i];
      const Eigen::Vector2d& b = h[(i + 1) % h.size()];
      report_.workspace_outline.push_back({camera_from_base * Eigen::Vector3d(a.x(), a.y(), 0),
                                           camera_from_base * Eigen::Vector3d(b.x(), b.y(), 0)});
    }
  }

  // With a table known from the frame, collision-free grasps rank first (issue
  // 12): on real frames the box model is the only evidence of room for the hand.
  const bool free_first = c.rank_collision_free_first || report_.plane_estimated;
  bool top_down = pose_known && c.approach_view != "camera";
  bool camera = !top_down || c.approach_view == "both";

  // The top-down view is rendered and planned on one thread while the camera
  // view is planned on the caller's (threads >= 2): the camera view does not
  // need the render, so the render no longer delays both views.
  TopDownView td;
  auto render = [&] {
    const auto t = Clock::now();
    // The table's surroundings only (walls, floor, the room beyond): the
    // top-down image stays small and its virtual camera above the table.
    Eigen::AlignedBox3d keep;
    const Eigen::AlignedBox3d* keep_ptr = nullptr;
    if (region.plane && region.box.empty()) {
      for (const Eigen::Vector2d& p : region.hull) keep.extend(Eigen::Vector3d(p.x(), p.y(), 0));
      keep.min() -= Eigen::Vector3d(0.10, 0.10, 0.05);
      keep.max() += Eigen::Vector3d(0.10, 0.10, c.max_item_height + 0.15);
      keep_ptr = &keep;
    }
    bool ok = true;
    try {
      // Real frames (the table found in them) have veil points at depth edges.
      td = render_top_down(frame.xyz, frame.width, frame.height, planning.camera_pose,
                           frame.intrinsics, c, keep_ptr,
                           report_.plane_estimated ? c.top_down_max_view_angle_deg : 90.0);
      report_.top_down_pixels = td.seen_pixels;
      report_.top_down_width = td.width;
      report_.top_down_height = td.height;
    } catch (const std::invalid_argument& e) {
      if (!report_.plane_estimated) throw;
      ok = false;  // e.g. no points above the table's extent: the camera view remains
      report_.support.note += std::string(report_.support.note.empty() ? "" : "; ") + e.what();
    }
    report_.times.render_ms = ms_since(t);
    return ok;
  };

  // Both views on the plugin's threads at once: each gets half of them, and the
  // view done first lends its thread to the other's angle search and sampling.
  const bool parallel = top_down && camera && c.threads >= 2;
  const int view_threads = parallel ? std::max(1, c.threads / 2) : c.threads;
  WorkSharing sharing(parallel ? 2 : 1);
  std::vector<ViewResult> results(2);
  auto run = [&](int which) {
    if (which == 0) {
      const ViewInput in{frame.xyz,
                         nullptr,
                         frame.width,
                         frame.height,
                         frame.intrinsics,
                         planning.camera_pose,
                         pose_known,
                         c.max_hole_px,
                         c.desired_grasp_depth,
                         GraspView::kCamera,
                         view_threads,
                         free_first,
                         false};
      results[0] = plan_view(in, planning, region, c, lines_[0], sharing);
    } else {
      const ViewInput in{nullptr,
                         td.depth.data(),
                         td.width,
                         td.height,
                         td.intrinsics,
                         td.pose,
                         true,
                         c.top_down_max_hole_px,
                         c.top_down_desired_grasp_depth,
                         GraspView::kTopDown,
                         view_threads,
                         free_first,
                         report_.plane_estimated};
      results[1] = plan_view(in, planning, region, c, lines_[1], sharing);
    }
  };
  if (parallel) {
    // The worker touches report_'s render fields and results[1] only. Each
    // thread lends itself to the other's loops once its own view is done (or
    // failed), so neither waits for a participant that never comes.
    std::exception_ptr failure;
    std::thread worker([&] {
      try {
        if (render()) run(1);
      } catch (...) {
        failure = std::current_exception();
      }
      sharing.lend_until_all_done();
    });
    std::exception_ptr own_failure;
    try {
      run(0);
    } catch (...) {
      own_failure = std::current_exception();
    }
    sharing.lend_until_all_done();
    worker.join();
    report_.lent_jobs = sharing.lent_jobs();
    if (own_failure) std::rethrow_exception(own_failure);
    if (failure) std::rethrow_exception(failure);
  } else {
    if (top_down && !render()) {
      top_down = false;
      camera = true;
    }
    if (camera) run(0);
    if (top_down) run(1);
  }
  std::vector<Grasp> candidates;
  for (int v = 0; v < 2; ++v) {
    merge(results[v].report, &report_);
    candidates.insert(candidates.end(), results[v].grasps.begin(), results[v].grasps.end());
  }
  report_.times.camera_view_ms = results[0].wall_ms;
  report_.times.top_down_view_ms = results[1].wall_ms;

  // Classes by the collision verdicts and the view (ranking.h: the top-down
  // view's free grasps first, robot_sim issue 5: 80 % held against 55 % for the
  // camera view's), then grasps near the item's weight, level closings, J_G. The
  // camera view is the fallback for what cannot be grasped from above (a box
  // wider than s_max both ways, lying flat) and for a top-down view whose grasps
  // all collide (clutter).
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Grasp& a, const Grasp& b) {
    return ranks_before(a, b, c, free_first);
  });
  if (static_cast<int>(candidates.size()) > c.top_n) candidates.resize(c.top_n);
  // Grasps were planned in the table frame: report them in the camera's, the
  // frame of a file whose pose is unknown.
  if (report_.plane_estimated)
    for (Grasp& g : candidates) transform_grasp(camera_from_base, &g);
  for (const Grasp& g : candidates) report_.colliding += !g.collision_free;
  report_.grasps = static_cast<int>(candidates.size());
  report_.all_colliding = !candidates.empty() && report_.colliding == report_.grasps;
  report_.times.total_ms = ms_since(t_start);
  report_.times.cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return candidates;
}

std::string Planner::last_report_json() const {
  const StageTimes& s = report_.times;
  nlohmann::json j;
  j["timings_ms"] = {{"plane", s.plane_ms},
                     {"render_top_down", s.render_ms},
                     {"prepare", s.prepare_ms},
                     {"densify", s.densify_ms},
                     {"normals", s.normals_ms},
                     {"planar", s.planar_ms},
                     {"robust", s.robust_ms},
                     {"collision", s.collision_ms},
                     {"camera_view", s.camera_view_ms},
                     {"top_down_view", s.top_down_view_ms},
                     {"total", s.total_ms},
                     {"cpu", s.cpu_ms}};
  j["counts"] = {{"valid_pixels", report_.valid_pixels},
                 {"top_down_pixels", report_.top_down_pixels},
                 {"top_down_size", {report_.top_down_width, report_.top_down_height}},
                 {"lent_jobs", report_.lent_jobs},
                 {"filled_pixels", report_.filled_pixels},
                 {"see_through_pixels", report_.see_through_pixels},
                 {"item_pixels", report_.item_pixels},
                 {"planar_per_angle", report_.planar_per_angle},
                 {"pairs_evaluated", report_.pairs_evaluated},
                 {"samples", report_.samples},
                 {"no_partner", report_.no_partner},
                 {"infeasible", report_.infeasible},
                 {"scored", report_.scored},
                 {"grasps", report_.grasps},
                 {"colliding", report_.colliding},
                 {"collision_checks", report_.collision_checks},
                 {"opened_wider", report_.opened_wider},
                 {"squared_or_slid", report_.squared_or_slid},
                 {"moves_into_unseen", report_.moves_into_unseen},
                 {"moves_near_others", report_.moves_near_others},
                 {"fitted_to_edges", report_.fitted_to_edges},
                 {"fits_refused", report_.fits_refused},
                 {"wide_searches", report_.wide_searches},
                 {"wide_fitted", report_.wide_fitted},
                 {"lone_item", report_.lone_item},
                 {"clear_of_unseen", report_.clear_of_unseen},
                 {"claim_checked", report_.claim_checked},
                 {"claim_collision_free", report_.claim_free}};
  j["all_colliding"] = report_.all_colliding;
  const SupportPlane& sp = report_.support;
  nlohmann::json plane = {{"estimated", report_.plane_estimated},
                          {"for_edges", report_.plane_for_edges},
                          {"note", sp.note}};
  if (sp.found) {
    plane["normal"] = {sp.plane.normal.x(), sp.plane.normal.y(), sp.plane.normal.z()};
    plane["offset"] = sp.plane.offset;
    plane["inlier_share"] = sp.inlier_share;
    plane["walls"] = sp.walls.size();
  }
  j["support_plane"] = plane;
  nlohmann::json outline = nlohmann::json::array();
  for (const auto& e : report_.workspace_outline)
    outline.push_back({{e[0].x(), e[0].y(), e[0].z()}, {e[1].x(), e[1].y(), e[1].z()}});
  j["workspace_outline_camera"] = outline;
  return j.dump();
}

}  // namespace checkout::grasp_klingbeil
