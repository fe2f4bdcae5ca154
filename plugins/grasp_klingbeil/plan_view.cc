#include "plan_view.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "edge_fit.h"
#include "gripper_collision.h"
#include "item_blobs.h"
#include "planar_grasps.h"
#include "robust_grasps.h"
#include "surface_normals.h"
#include "top_down_view.h"
#include "unseen_space.h"

namespace checkout::grasp_klingbeil {
namespace {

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

}  // namespace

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
  if (in.view == GraspView::kTopDown) c.narrow_pair_spacing = c.top_down_narrow_pair_spacing;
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
  if (in.view == GraspView::kTopDown) rep.see_through_pixels += drop_see_through(img, c);
  rep.filled_pixels += densify(img, c);
  if (region.active()) rep.item_pixels += mark_items(img, in.pose, region, c);
  rep.times.densify_ms += ms_since(t);
  for (int i = 0; i < img.width * img.height; ++i) rep.valid_pixels += img.valid(i);
  // From above, the items as blobs: a lone item gets more search angles, and
  // only an item clear of the others has its grasps squared and slid.
  const bool top = in.view == GraspView::kTopDown;
  const bool moves = top && (c.align_closing || c.slide_to_weight);
  ItemBlobs blobs;
  if (top && (moves || !c.lone_item_search_angles_deg.empty())) blobs = find_item_blobs(img, c);
  if (blobs.lone() && !c.lone_item_search_angles_deg.empty()) {
    c.search_angles_deg = c.lone_item_search_angles_deg;
    rep.lone_item = true;
  }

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
  // The top-down view's angles depend on the scene (a lone item gets more).
  bool same_angles = lines.size() == c.search_angles_deg.size();
  for (size_t a = 0; same_angles && a < lines.size(); ++a)
    same_angles = lines[a].angle_deg() == c.search_angles_deg[a];
  if (!same_angles) lines.clear();
  if (lines.empty()) {
    lines.reserve(c.search_angles_deg.size());
    for (double a : c.search_angles_deg) lines.emplace_back(img.width, img.height, a);
  }
  std::vector<AnglePlanarGrasps> planar(lines.size());
  // From above a free grasp near the item's weight ranks first (plan()'s order),
  // and the J_G order's first top_n need not hold one: more candidates are drawn.
  const bool want_centred = in.view == GraspView::kTopDown;
  const int max_candidates =
      in.collision_free_first || want_centred ? c.candidate_factor * c.top_n : c.top_n;
  // The base frame's up axis (the table normal) seen from this view.
  const Eigen::Vector3d table_normal = in.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  // Planar grasps up to `max_spread`, then the robust ones among them.
  auto search = [&](double max_spread) {
    auto t0 = Clock::now();
    PlannerConfig cp = c;
    cp.max_spread = max_spread;
    sharing.parallel_for(static_cast<int>(lines.size()), c.threads, [&](int a) {
      planar[a] = find_planar_grasps(img, normals, edge_normals, lines[a], cp);
    });
    for (size_t a = 0; a < planar.size(); ++a) {
      if (rep.planar_per_angle.size() <= a) rep.planar_per_angle.push_back(0);
      rep.planar_per_angle[a] += static_cast<int64_t>(planar[a].grasps.size());
      rep.pairs_evaluated += planar[a].pairs_evaluated;
    }
    rep.times.planar_ms += ms_since(t0);
    t0 = Clock::now();
    SamplingStats st;
    std::vector<RobustGrasp> found = find_robust_grasps(
        img, planar, c, max_candidates, &st, in.pose_known ? &table_normal : nullptr, &sharing);
    rep.samples += st.samples;
    rep.no_partner += st.no_partner;
    rep.infeasible += st.infeasible;
    rep.scored += st.scored;
    rep.times.robust_ms += ms_since(t0);
    return found;
  };
  std::vector<RobustGrasp> robust = search(c.max_spread);
  // An isolated item wider between its outermost pixels than max_spread on
  // every line, yet no wider between its sides: searched again wider, each
  // such grasp then kept only if fitted between the item's edge lines (below).
  const bool wide = moves && blobs.lone() && robust.empty() && c.edge_fit_clearance > 0 &&
                    c.edge_fit_max_outer_spread > c.max_spread;
  if (wide) {
    ++rep.wide_searches;
    robust = search(c.edge_fit_max_outer_spread);
  }

  t = Clock::now();
  // Checked against the planning image's points: nearest point per block, so no
  // thinner than the full frame, at a quarter of the cost.
  const SceneCloud scene{img.xyz.data(), img.width, img.height, img.intrinsics};
  // From above, the space the real camera could not see (an item's shadow) may
  // hold a neighbour: the boxes are also counted against it.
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
      const bool may_move = moves && on_isolated_item(blobs, img, robust[r], c);
      // A long item is closed square to its long axis.
      std::optional<Eigen::Vector2d> across;
      if (may_move && blobs.known)
        if (const int l = blob_under(blobs, img, robust[r]))
          if (const auto axis = long_axis(blobs, l, c))
            across = Eigen::Vector2d(-axis->y(), axis->x());
      rep.moves_near_others += moves && !may_move;
      for (const auto& [align, slide] : {std::pair{true, true}, {true, false}, {false, true}}) {
        if (!may_move) break;
        if ((align && !c.align_closing) || (slide && !c.slide_to_weight)) continue;
        RobustGrasp moved = robust[r];
        bool changed = align && align_closing(img, c, &moved, across ? &*across : nullptr);
        if (slide) changed = slide_to_weight(img, c, &moved) || changed;
        if (!changed) continue;
        const std::array<Box, 3> boxes = gripper_boxes(moved, c);
        const std::array<int, 3> p = count_points_in_boxes(boxes, scene);
        if (std::max({p[0], p[1], p[2]}) >= c.collision_min_points) continue;
        if (!counted) {
          unseen_before = count_points_in_boxes(unseen_boxes(robust[r], c), unseen_scene);
          counted = true;
        }
        const std::array<int, 3> q = count_points_in_boxes(unseen_boxes(moved, c), unseen_scene);
        if (reaches_further_into_unseen(unseen_before, q, c)) {
          ++rep.moves_into_unseen;
          continue;
        }
        robust[r] = moved;
        ++rep.squared_or_slid;
        break;
      }
      // Where the hand opens hardly wider than the item: square and centred
      // between its measured edges, under the same conditions as the moves.
      // A grasp of the wide search goes between the item's edge lines, or not at all.
      const bool over = robust[r].spread > c.max_spread;
      RobustGrasp fitted = robust[r];
      bool kept = !over;
      if (may_move && fit_between_edges(img, blobs, blob_under(blobs, img, robust[r]), c, &fitted,
                                        over ? EdgeMeasure::kEdgeLines : EdgeMeasure::kOutermost)) {
        const std::array<int, 3> p = count_points_in_boxes(gripper_boxes(fitted, c), scene);
        const std::array<int, 3> before =
            count_points_in_boxes(unseen_boxes(robust[r], c), unseen_scene);
        const std::array<int, 3> after =
            count_points_in_boxes(unseen_boxes(fitted, c), unseen_scene);
        if (std::max({p[0], p[1], p[2]}) >= c.collision_min_points) {
          ++rep.fits_refused;
        } else if (c.edge_fit_stays_out_of_unseen &&
                   reaches_further_into_unseen(before, after, c)) {
          ++rep.fits_refused;
          ++rep.moves_into_unseen;
        } else {
          robust[r] = fitted;
          ++rep.fitted_to_edges;
          rep.wide_fitted += over;
          kept = true;
        }
      } else {
        rep.fits_refused += over;
      }
      if (!kept) continue;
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
      g.points_in_unseen = count_points_in_boxes(unseen_boxes(robust[r], c), unseen_scene);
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
  out->see_through_pixels += v.see_through_pixels;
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
  out->moves_near_others += v.moves_near_others;
  out->fitted_to_edges += v.fitted_to_edges;
  out->fits_refused += v.fits_refused;
  out->wide_searches += v.wide_searches;
  out->wide_fitted += v.wide_fitted;
  out->lone_item = out->lone_item || v.lone_item;
  out->clear_of_unseen += v.clear_of_unseen;
}

}  // namespace checkout::grasp_klingbeil
