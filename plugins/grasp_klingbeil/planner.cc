#include "planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "gripper_collision.h"
#include "planar_grasps.h"
#include "robust_grasps.h"
#include "surface_normals.h"
#include "top_down_view.h"

namespace checkout::grasp_klingbeil {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_frame(const DepthFrameView& f) {
  if (f.width <= 0 || f.height <= 0) throw std::invalid_argument("depth frame has zero size");
  if (f.width > 10000 || f.height > 10000) throw std::invalid_argument("depth frame larger than 10000 px");
  if (!f.xyz) throw std::invalid_argument("depth frame has no xyz buffer");
  const Intrinsics& k = f.intrinsics;
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw std::invalid_argument("depth frame intrinsics need fx, fy > 0 and finite cx, cy");
}

// Runs job(i) for i in [0, n) on `threads` threads (the caller's included).
template <class Job>
void parallel_for(int n, int threads, Job&& job) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) job(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

// `view_pose` is the planning view's optical frame in the base frame; contacts are
// projected into the input camera for contact_px.
Grasp to_base_frame(const RobustGrasp& r, const Eigen::Isometry3d& view_pose, const DepthFrameView& frame,
                    const PlannerConfig& c) {
  const Eigen::Isometry3d& T = view_pose;
  const Eigen::Isometry3d to_input = frame.camera_pose.inverse();
  const Intrinsics& k = frame.intrinsics;
  Grasp g;
  const Eigen::Matrix3d R = T.linear() * r.rotation;
  g.position = T * r.position;
  g.orientation = Eigen::Quaterniond(R).normalized();
  g.approach = R.col(0);
  g.closing = R.col(1);
  g.spread = r.spread;
  g.grasp_depth = r.grasp_depth;
  g.score = r.score;
  for (int i = 0; i < 2; ++i) {
    g.contact[i] = T * r.contact[i];
    const Eigen::Vector3d p = to_input * g.contact[i];
    g.contact_px[i] = {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
  }
  g.pregrasp = g.position - c.pregrasp_distance * g.approach;
  g.search_angle_deg = c.search_angles_deg[r.angle];
  g.closing_level = r.closing_level;
  return g;
}

// PCL's smoothing window straddles an occluding edge within half its size of
// it; those normals lean toward the edge and fake side walls on top faces.
void drop_normals_near_edges(const PlanningImage& img, const std::vector<float>& edge_normals,
                             const PlannerConfig& c, std::vector<float>* normals) {
  const int r = static_cast<int>(std::ceil(0.5 * c.normal_smoothing_size));
  const int w = img.width, h = img.height;
  std::vector<uint8_t> near(static_cast<size_t>(w) * h, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (std::isnan(edge_normals[2 * (v * w + u)])) continue;
      for (int dv = std::max(0, v - r); dv <= std::min(h - 1, v + r); ++dv)
        for (int du = std::max(0, u - r); du <= std::min(w - 1, u + r); ++du) near[dv * w + du] = 1;
    }
  for (size_t i = 0; i < near.size(); ++i)
    if (near[i] && std::isnan(edge_normals[2 * i]))
      for (int a = 0; a < 3; ++a) (*normals)[3 * i + a] = std::numeric_limits<float>::quiet_NaN();
}

}  // namespace

Planner::Planner(PlannerConfig config) : config_(std::move(config)) { validate(config_); }

std::vector<Grasp> Planner::plan(const DepthFrameView& frame) {
  check_frame(frame);
  report_ = PlanReport{};
  const PlannerConfig& c = config_;
  const auto t_start = Clock::now();
  const std::clock_t cpu_start = std::clock();

  // An identity pose is a frame from a file, whose base frame is unknown: only the
  // camera's own view can be planned in, with no table-plane preference.
  const bool pose_known = !frame.camera_pose.matrix().isIdentity(1e-12);
  const bool top_down = pose_known && c.approach_view != "camera";
  const bool camera = !top_down || c.approach_view == "both";
  std::vector<Grasp> candidates;
  if (camera) {
    const ViewInput in{frame.xyz, frame.width, frame.height, frame.intrinsics, frame.camera_pose, pose_known,
                       c.max_hole_px, c.desired_grasp_depth, GraspView::kCamera};
    plan_view(in, frame, &candidates);
  }
  if (top_down) {
    const auto t = Clock::now();
    const TopDownView v =
        render_top_down(frame.xyz, frame.width, frame.height, frame.camera_pose, frame.intrinsics, c);
    report_.times.prepare_ms += ms_since(t);
    report_.top_down_pixels = v.seen_pixels;
    const ViewInput in{v.xyz.data(), v.width, v.height, v.intrinsics, v.pose, true, c.top_down_max_hole_px,
                       c.top_down_desired_grasp_depth, GraspView::kTopDown};
    plan_view(in, frame, &candidates);
  }

  // Collision-free first (when asked), then the top-down view's grasps (robot_sim,
  // issue 5: 80 % held against 55 % for the camera view's; collision-free ones
  // first among them), then grasps near the item's middle, then level closings,
  // then J_G. The camera view is the fallback for what cannot be grasped from
  // above (a box wider than s_max both ways, lying flat).
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Grasp& a, const Grasp& b) {
    if (c.rank_collision_free_first && a.collision_free != b.collision_free) return a.collision_free;
    if (a.view != b.view) return a.view == GraspView::kTopDown;
    // From above the gripper boxes are a faithful model (the hand moves along the
    // view axis, beside what the view saw), so their verdict ranks: robot_sim, 9 of
    // 13 failures in 200 trials were top-down grasps flagged colliding.
    if (a.view == GraspView::kTopDown && a.collision_free != b.collision_free) return a.collision_free;
    const bool a_centred = a.centre_offset <= c.max_centre_offset, b_centred = b.centre_offset <= c.max_centre_offset;
    if (a_centred != b_centred) return a_centred;
    if (a.closing_level != b.closing_level) return a.closing_level;
    return a.score > b.score;
  });
  if (static_cast<int>(candidates.size()) > c.top_n) candidates.resize(c.top_n);
  for (const Grasp& g : candidates) report_.colliding += !g.collision_free;
  report_.grasps = static_cast<int>(candidates.size());
  report_.times.total_ms = ms_since(t_start);
  report_.times.cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return candidates;
}

void Planner::plan_view(const ViewInput& in, const DepthFrameView& frame, std::vector<Grasp>* out) {
  PlannerConfig c = config_;
  c.max_hole_px = in.max_hole_px;
  c.desired_grasp_depth = in.desired_grasp_depth;

  auto t = Clock::now();
  PlanningImage img = make_planning_image(in.xyz, in.width, in.height, in.intrinsics, c);
  report_.times.prepare_ms += ms_since(t);

  t = Clock::now();
  report_.filled_pixels += densify(img, c);
  report_.times.densify_ms += ms_since(t);
  for (int i = 0; i < img.width * img.height; ++i) report_.valid_pixels += img.valid(i);

  t = Clock::now();
  std::vector<float> normals = estimate_normals(img, c);
  const std::vector<float> edge_normals = occluding_edge_normals(img, c);
  if (c.distrust_normals_near_edges) drop_normals_near_edges(img, edge_normals, c, &normals);
  report_.times.normals_ms += ms_since(t);

  t = Clock::now();
  const std::pair<int, int> size{img.width, img.height};
  // Top-down views change size with the scene: keep the cache small.
  if (!lines_.count(size) && lines_.size() >= 4) lines_.clear();
  std::vector<SearchLines>& lines = lines_[size];
  if (lines.empty())
    for (double a : c.search_angles_deg) lines.emplace_back(img.width, img.height, a);
  std::vector<AnglePlanarGrasps> planar(lines.size());
  parallel_for(static_cast<int>(lines.size()), c.threads,
               [&](int a) { planar[a] = find_planar_grasps(img, normals, edge_normals, lines[a], c); });
  for (size_t a = 0; a < planar.size(); ++a) {
    if (report_.planar_per_angle.size() <= a) report_.planar_per_angle.push_back(0);
    report_.planar_per_angle[a] += static_cast<int64_t>(planar[a].grasps.size());
    report_.pairs_evaluated += planar[a].pairs_evaluated;
  }
  report_.times.planar_ms += ms_since(t);

  t = Clock::now();
  SamplingStats st;
  const int max_candidates = c.rank_collision_free_first ? c.candidate_factor * c.top_n : c.top_n;
  // The base frame's up axis (the table normal) seen from this view.
  const Eigen::Vector3d table_normal = in.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::vector<RobustGrasp> robust =
      find_robust_grasps(img, planar, c, max_candidates, &st, in.pose_known ? &table_normal : nullptr);
  report_.samples += st.samples;
  report_.no_partner += st.no_partner;
  report_.infeasible += st.infeasible;
  report_.scored += st.scored;
  report_.times.robust_ms += ms_since(t);

  t = Clock::now();
  // Checked against the planning image's points: nearest point per block, so no
  // thinner than the full frame, at a quarter of the cost.
  const SceneCloud scene{img.xyz.data(), img.width, img.height, img.intrinsics};
  int free = 0;
  for (size_t r = 0; r < robust.size(); ++r) {
    if (static_cast<int>(r) >= c.top_n && free >= c.top_n) break;
    if (in.view == GraspView::kTopDown) widen_toward_unseen(img, c, &robust[r]);
    Grasp g = to_base_frame(robust[r], in.pose, frame, c);
    g.view = in.view;
    if (in.view == GraspView::kTopDown) g.centre_offset = centre_offset(img, robust[r]);
    g.points_in_boxes = count_points_in_boxes(gripper_boxes(robust[r], c), scene);
    ++report_.collision_checks;
    g.collision_free = true;
    for (int n : g.points_in_boxes) g.collision_free = g.collision_free && n < c.collision_min_points;
    if (static_cast<int>(r) < c.top_n) {
      ++report_.claim_checked;
      report_.claim_free += g.collision_free;
    }
    free += g.collision_free;
    out->push_back(g);
  }
  report_.times.collision_ms += ms_since(t);
}

std::string Planner::last_report_json() const {
  const StageTimes& s = report_.times;
  nlohmann::json j;
  j["timings_ms"] = {{"prepare", s.prepare_ms},   {"densify", s.densify_ms}, {"normals", s.normals_ms},
                     {"planar", s.planar_ms},     {"robust", s.robust_ms},   {"collision", s.collision_ms},
                     {"total", s.total_ms},       {"cpu", s.cpu_ms}};
  j["counts"] = {{"valid_pixels", report_.valid_pixels},
                 {"top_down_pixels", report_.top_down_pixels},
                 {"filled_pixels", report_.filled_pixels},
                 {"planar_per_angle", report_.planar_per_angle},
                 {"pairs_evaluated", report_.pairs_evaluated},
                 {"samples", report_.samples},
                 {"no_partner", report_.no_partner},
                 {"infeasible", report_.infeasible},
                 {"scored", report_.scored},
                 {"grasps", report_.grasps},
                 {"colliding", report_.colliding},
                 {"collision_checks", report_.collision_checks},
                 {"claim_checked", report_.claim_checked},
                 {"claim_collision_free", report_.claim_free}};
  return j.dump();
}

}  // namespace checkout::grasp_klingbeil
