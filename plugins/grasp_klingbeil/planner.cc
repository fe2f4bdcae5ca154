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

#include "gripper_collision.h"
#include "planar_grasps.h"
#include "ranking.h"
#include "robust_grasps.h"
#include "surface_normals.h"
#include "top_down_view.h"
#include "unseen_space.h"
#include "work_sharing.h"

namespace checkout::grasp_klingbeil {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_frame(const DepthFrameView& f) {
  if (f.width <= 0 || f.height <= 0) throw std::invalid_argument("depth frame has zero size");
  if (f.width > 10000 || f.height > 10000)
    throw std::invalid_argument("depth frame larger than 10000 px");
  if (!f.xyz) throw std::invalid_argument("depth frame has no xyz buffer");
  const Intrinsics& k = f.intrinsics;
  if (!(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw std::invalid_argument("depth frame intrinsics need fx, fy > 0 and finite cx, cy");
}

// Where contacts may lie. Base frame = the frame the views' poses are given in
// (the robot base, or the table frame when the table was found in the frame).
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

// One organized cloud to plan in, with its optical frame in the base frame.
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

// `view_pose` is the planning view's optical frame in the base frame; contacts are
// projected into the input camera for contact_px.
Grasp to_base_frame(const RobustGrasp& r, const Eigen::Isometry3d& view_pose,
                    const DepthFrameView& frame, const PlannerConfig& c) {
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

// A real sensor's flank points scatter a few mm outside the silhouette that
// the top-down contacts sit on, where the boxes of a finger standing
// finger_clearance outside them find them. Opens such a finger wider in 2 mm
// steps, up to config.top_down_max_extra_opening and max_spread, until the
// unchanged boxes are free: the same hand, pre-shaped wider, closing onto the
// same contacts. @returns true (and updates g, pts) if an opening is free.
bool open_wider(RobustGrasp* g, const SceneCloud& scene, const PlannerConfig& c,
                std::array<int, 3>* pts) {
  constexpr double kStep = 0.002;
  const Eigen::Vector3d closing = g->rotation.col(1);
  for (double extra = kStep; extra <= c.top_down_max_extra_opening + 1e-9; extra += kStep) {
    RobustGrasp t = *g;
    for (int side = 0; side < 2; ++side) {
      if ((*pts)[side] < c.collision_min_points) continue;
      t.contact[side] += extra * (side == 0 ? -closing : closing);
      t.spread += extra;
    }
    if (t.spread > c.max_spread || t.spread == g->spread) return false;
    t.position = 0.5 * (t.contact[0] + t.contact[1]);
    const std::array<int, 3> p = count_points_in_boxes(gripper_boxes(t, c), scene);
    if (p[0] < c.collision_min_points && p[1] < c.collision_min_points &&
        p[2] < c.collision_min_points) {
      *g = t;
      *pts = p;
      return true;
    }
  }
  return false;
}

void transform_grasp(const Eigen::Isometry3d& T, Grasp* g) {
  g->position = T * g->position;
  g->orientation = Eigen::Quaterniond(T.linear() * g->orientation.toRotationMatrix()).normalized();
  g->approach = T.linear() * g->approach;
  g->closing = T.linear() * g->closing;
  for (auto& p : g->contact) p = T * p;
  g->pregrasp = T * g->pregrasp;
}

// The pixels whose smoothed normal find_planar_grasps never reads: no contact
// may lie there, or an occluding edge's normal stands in for it, or (with
// distrust_normals_near_edges) PCL's smoothing window straddles an occluding
// edge within half its size of it: those normals lean toward the edge and fake
// side walls on top faces, so they are left NaN.
std::vector<uint8_t> normals_not_needed(const PlanningImage& img,
                                        const std::vector<float>& edge_normals,
                                        const PlannerConfig& c) {
  const int w = img.width, h = img.height;
  std::vector<uint8_t> skip(static_cast<size_t>(w) * h, 0);
  const int r = c.distrust_normals_near_edges
                    ? static_cast<int>(std::ceil(0.5 * c.normal_smoothing_size))
                    : 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (!img.contact_allowed(i)) skip[i] = 1;
      if (std::isnan(edge_normals[2 * i])) continue;
      for (int dv = std::max(0, v - r); dv <= std::min(h - 1, v + r); ++dv)
        for (int du = std::max(0, u - r); du <= std::min(w - 1, u + r); ++du) skip[dv * w + du] = 1;
    }
  return skip;
}

// Marks the pixels a contact may lie on: with a table, what stands between
// min_item_height and max_item_height above it, off the walls; inside the
// workspace box if one is given, else above the table's extent. Single pixels
// (fewer than three item neighbours) are sensor noise, not items.
int mark_items(PlanningImage& img, const Eigen::Isometry3d& base_from_view, const ItemRegion& reg,
               const PlannerConfig& c) {
  const int w = img.width, h = img.height;
  std::vector<uint8_t> raw(static_cast<size_t>(w) * h, 0);
  for (int i = 0; i < w * h; ++i) {
    if (!img.valid(i)) continue;
    const Eigen::Vector3d p_b =
        base_from_view * Eigen::Vector3d(img.xyz[3 * i], img.xyz[3 * i + 1], img.xyz[3 * i + 2]);
    if (reg.plane && (p_b.z() < c.min_item_height || p_b.z() > c.max_item_height)) continue;
    const Eigen::Vector3d p_o = reg.output_from_base * p_b;
    if (!reg.box.empty()) {
      bool in = true;
      for (int a = 0; a < 3; ++a) in = in && p_o[a] >= reg.box[a] && p_o[a] <= reg.box[a + 3];
      if (!in) continue;
    } else if (reg.plane && !inside_convex(reg.hull, p_b.x(), p_b.y())) {
      continue;
    }
    bool on_wall = false;
    for (const Plane& wall : reg.walls)
      on_wall = on_wall || std::abs(wall.distance(p_o)) < c.plane_distance_threshold;
    if (!on_wall) raw[i] = 1;
  }
  img.item.assign(raw.size(), 0);
  int count = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      if (!raw[i]) continue;
      int n = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du || dv) && uu >= 0 && vv >= 0 && uu < w && vv < h) n += raw[vv * w + uu];
        }
      if (n >= 3) {
        img.item[i] = 1;
        ++count;
      }
    }
  return count;
}

// What planning in one view found, merged into the plan's report afterwards
// (views may run at the same time).
struct ViewResult {
  std::vector<Grasp> grasps;
  PlanReport report;
  double wall_ms = 0;
};

ViewResult plan_view(const ViewInput& in, const DepthFrameView& frame, const ItemRegion& region,
                     const PlannerConfig& config,
                     std::map<std::pair<int, int>, std::vector<SearchLines>>& lines_cache,
                     WorkSharing& sharing) {
  const auto t_view = Clock::now();
  ViewResult res;
  PlanReport& rep = res.report;
  PlannerConfig c = config;
  c.max_hole_px = in.max_hole_px;
  c.desired_grasp_depth = in.desired_grasp_depth;
  c.threads = in.threads;
  if (in.view == GraspView::kTopDown && !c.top_down_search_angles_deg.empty())
    c.search_angles_deg = c.top_down_search_angles_deg;

  auto t = Clock::now();
  PlanningImage img =
      in.xyz ? make_planning_image(in.xyz, in.width, in.height, in.intrinsics, c)
             : make_planning_image_from_depth(in.depth, in.width, in.height, in.intrinsics, c);
  if (region.table) {
    // The table in this view's frame: height = n_b . (pose p) + d_b.
    const Eigen::Vector3d n = in.pose.linear().transpose() * region.table->normal;
    for (int a = 0; a < 3; ++a) img.plane_n[a] = static_cast<float>(n[a]);
    img.plane_d =
        static_cast<float>(region.table->normal.dot(in.pose.translation()) + region.table->offset);
    img.min_item_height = static_cast<float>(c.min_item_height);
  }
  rep.times.prepare_ms += ms_since(t);

  t = Clock::now();
  rep.filled_pixels += densify(img, c);
  if (region.active()) rep.item_pixels += mark_items(img, in.pose, region, c);
  rep.times.densify_ms += ms_since(t);
  for (int i = 0; i < img.width * img.height; ++i) rep.valid_pixels += img.valid(i);

  t = Clock::now();
  const std::vector<float> edge_normals = occluding_edge_normals(img, c);
  const std::vector<uint8_t> skip = normals_not_needed(img, edge_normals, c);
  const std::vector<float> normals = estimate_normals(img, c, &skip, &sharing, c.threads);
  rep.times.normals_ms += ms_since(t);

  t = Clock::now();
  const std::pair<int, int> size{img.width, img.height};
  // Top-down views change size with the scene: keep the cache small.
  if (!lines_cache.count(size) && lines_cache.size() >= 4) lines_cache.clear();
  std::vector<SearchLines>& lines = lines_cache[size];
  if (lines.empty()) {
    lines.reserve(c.search_angles_deg.size());
    for (double a : c.search_angles_deg) lines.emplace_back(img.width, img.height, a);
  }
  std::vector<AnglePlanarGrasps> planar(lines.size());
  sharing.parallel_for(static_cast<int>(lines.size()), c.threads, [&](int a) {
    planar[a] = find_planar_grasps(img, normals, edge_normals, lines[a], c);
  });
  for (size_t a = 0; a < planar.size(); ++a) {
    rep.planar_per_angle.push_back(static_cast<int64_t>(planar[a].grasps.size()));
    rep.pairs_evaluated += planar[a].pairs_evaluated;
  }
  rep.times.planar_ms += ms_since(t);

  t = Clock::now();
  SamplingStats st;
  // From above a free grasp near the item's weight ranks first (plan()'s order),
  // and the J_G order's first top_n need not hold one: more candidates are drawn.
  const bool want_centred = in.view == GraspView::kTopDown;
  const int max_candidates =
      in.collision_free_first || want_centred ? c.candidate_factor * c.top_n : c.top_n;
  // The base frame's up axis (the table normal) seen from this view.
  const Eigen::Vector3d table_normal = in.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::vector<RobustGrasp> robust = find_robust_grasps(
      img, planar, c, max_candidates, &st, in.pose_known ? &table_normal : nullptr, &sharing);
  rep.samples += st.samples;
  rep.no_partner += st.no_partner;
  rep.infeasible += st.infeasible;
  rep.scored += st.scored;
  rep.times.robust_ms += ms_since(t);

  t = Clock::now();
  // Checked against the planning image's points: nearest point per block, so no
  // thinner than the full frame, at a quarter of the cost.
  const SceneCloud scene{img.xyz.data(), img.width, img.height, img.intrinsics};
  // From above, the space the real camera could not see (an item's shadow) may
  // hold a neighbour: the boxes are also counted against it.
  const bool top = in.view == GraspView::kTopDown;
  std::vector<float> unseen;
  SceneCloud unseen_scene = scene;
  if (top) {
    const Eigen::Vector3d camera = in.pose.inverse() * frame.camera_pose.translation();
    unseen = unseen_space(img, camera, c.unseen_height_margin);
    unseen_scene.xyz = unseen.data();
  }
  const bool want_clear = top && c.rank_clear_of_unseen;
  int free = 0, free_centred = 0, free_clear = 0;
  for (size_t r = 0; r < robust.size(); ++r) {
    if (static_cast<int>(r) >= c.top_n && free >= c.top_n && (!want_centred || free_centred > 0) &&
        (!want_clear || free_clear > 0))
      break;
    if (top) {
      widen_toward_unseen(img, c, &robust[r]);
      // Square to the item and onto its weight, or either alone, where the
      // hand stays free and reaches no further into the unseen space.
      std::array<int, 3> unseen_before{};
      bool counted = false;
      for (const auto& [align, slide] : {std::pair{true, true}, {true, false}, {false, true}}) {
        if ((align && !c.align_closing) || (slide && !c.slide_to_weight)) continue;
        RobustGrasp moved = robust[r];
        bool changed = align && align_closing(img, c, &moved);
        if (slide) changed = slide_to_weight(img, c, &moved) || changed;
        if (!changed) continue;
        const std::array<Box, 3> boxes = gripper_boxes(moved, c);
        const std::array<int, 3> p = count_points_in_boxes(boxes, scene);
        if (std::max({p[0], p[1], p[2]}) >= c.collision_min_points) continue;
        if (!counted) {
          unseen_before = count_points_in_boxes(gripper_boxes(robust[r], c), unseen_scene);
          counted = true;
        }
        const std::array<int, 3> q = count_points_in_boxes(boxes, unseen_scene);
        if (reaches_further_into_unseen(unseen_before, q, c)) {
          ++rep.moves_into_unseen;
          continue;
        }
        robust[r] = moved;
        ++rep.squared_or_slid;
        break;
      }
    }
    std::array<int, 3> pts = count_points_in_boxes(gripper_boxes(robust[r], c), scene);
    ++rep.collision_checks;
    if (in.open_wider && in.view == GraspView::kTopDown && pts[2] < c.collision_min_points &&
        (pts[0] >= c.collision_min_points || pts[1] >= c.collision_min_points))
      rep.opened_wider += open_wider(&robust[r], scene, c, &pts);
    Grasp g = to_base_frame(robust[r], in.pose, frame, c);
    g.view = in.view;
    if (in.view == GraspView::kTopDown) g.centre_offset = centre_offset(img, robust[r]);
    g.points_in_boxes = pts;
    g.collision_free = true;
    for (int n : g.points_in_boxes)
      g.collision_free = g.collision_free && n < c.collision_min_points;
    if (top && g.collision_free) {  // a colliding grasp's class does not depend on it
      g.points_in_unseen = count_points_in_boxes(gripper_boxes(robust[r], c), unseen_scene);
      g.clear_of_unseen = g.collision_free;
      for (int n : g.points_in_unseen)
        g.clear_of_unseen = g.clear_of_unseen && n < c.collision_min_points;
      rep.clear_of_unseen += g.clear_of_unseen;
    }
    if (static_cast<int>(r) < c.top_n) {
      ++rep.claim_checked;
      rep.claim_free += g.collision_free;
    }
    free += g.collision_free;
    free_centred += g.collision_free && g.centre_offset <= c.max_centre_offset;
    free_clear += g.clear_of_unseen;
    res.grasps.push_back(g);
  }
  rep.times.collision_ms += ms_since(t);
  res.wall_ms = ms_since(t_view);
  return res;
}

void merge(const PlanReport& v, PlanReport* out) {
  StageTimes& s = out->times;
  s.prepare_ms += v.times.prepare_ms;
  s.densify_ms += v.times.densify_ms;
  s.normals_ms += v.times.normals_ms;
  s.planar_ms += v.times.planar_ms;
  s.robust_ms += v.times.robust_ms;
  s.collision_ms += v.times.collision_ms;
  out->filled_pixels += v.filled_pixels;
  out->valid_pixels += v.valid_pixels;
  out->item_pixels += v.item_pixels;
  for (size_t a = 0; a < v.planar_per_angle.size(); ++a) {
    if (out->planar_per_angle.size() <= a) out->planar_per_angle.push_back(0);
    out->planar_per_angle[a] += v.planar_per_angle[a];
  }
  out->pairs_evaluated += v.pairs_evaluated;
  out->samples += v.samples;
  out->no_partner += v.no_partner;
  out->infeasible += v.infeasible;
  out->scored += v.scored;
  out->claim_checked += v.claim_checked;
  out->claim_free += v.claim_free;
  out->collision_checks += v.collision_checks;
  out->opened_wider += v.opened_wider;
  out->squared_or_slid += v.squared_or_slid;
  out->moves_into_unseen += v.moves_into_unseen;
  out->clear_of_unseen += v.clear_of_unseen;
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
