#include "planar_grasps.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace checkout::grasp_klingbeil {
namespace {

// One line gathered into contiguous arrays: the inner loop runs over these.
constexpr int kBlock = 8;  // pixels per skip block of the scan

struct LineBuffer {
  std::vector<float> x, y, z;
  // Least depth of the surface outside a contact, over the finger's width beyond
  // it (toward the line's start for a first contact, its end for a second): a
  // finger sliding down a hidden side must stop short of it.
  std::vector<float> free_before, free_after;
  // Per block of kBlock pixels: its least depth, and whether the scan must stop
  // in it (a right contact or a hole).
  std::vector<float> block_min;
  std::vector<uint8_t> block_stop;
  // Contact normal (x, y in the camera frame: only its part across the approach
  // matters) and its component along the walk direction e.
  std::vector<float> nx, ny, n_along;
  std::vector<uint8_t> left, right, occl_left, occl_right;
  std::vector<int32_t> px;
  // The float arrays are written before they are read (free_* only where a
  // contact needs them); the flags are read at every pixel, holes included.
  void resize(int n) {
    for (auto* v : {&x, &y, &z, &free_before, &free_after, &nx, &ny, &n_along}) v->resize(n);
    for (auto* v : {&left, &right, &occl_left, &occl_right}) v->assign(n, 0);
    px.resize(n);
    block_min.assign((n + kBlock - 1) / kBlock, INFINITY);
    block_stop.assign((n + kBlock - 1) / kBlock, 0);
  }
};

// Least depth over the pixels from k + dir outward while they lie within the
// finger's reach of pixel k (perpendicular to the axis); +inf past the image,
// the first pixel always counts, holes end the walk.
float free_depth(const LineBuffer& b, int k, int dir, float reach2) {
  float least = INFINITY;
  const int n = static_cast<int>(b.z.size());
  for (int t = k + dir; t >= 0 && t < n; t += dir) {
    if (std::isnan(b.z[t])) break;
    const float dx = b.x[t] - b.x[k] * b.z[t] / b.z[k], dy = b.y[t] - b.y[k] * b.z[t] / b.z[k];
    if (t != k + dir && dx * dx + dy * dy > reach2) break;
    least = std::min(least, b.z[t]);
  }
  return least;
}

float fit(float value, float desired) {
  if (!(value > 0)) return 0.f;
  return std::min(value / desired, desired / value);
}

}  // namespace

AnglePlanarGrasps find_planar_grasps(const PlanningImage& img, const std::vector<float>& normals,
                                     const std::vector<float>& edge_normals,
                                     const SearchLines& lines, const PlannerConfig& c) {
  AnglePlanarGrasps out;
  out.lines = &lines;
  out.line_begin.reserve(lines.count() + 1);

  // The walk direction in the camera frame, perpendicular to the optical axis.
  float ex = static_cast<float>(lines.du() / img.intrinsics.fx);
  float ey = static_cast<float>(lines.dv() / img.intrinsics.fy);
  const float el = std::hypot(ex, ey);
  ex /= el;
  ey /= el;

  const float tau = static_cast<float>(c.min_normal_alignment);
  const float dmax = static_cast<float>(c.max_grasp_depth);
  const float ddes = static_cast<float>(c.desired_grasp_depth);
  const float smax = static_cast<float>(c.max_spread);
  const float smin = static_cast<float>(c.min_spread);
  const float sdes = static_cast<float>(c.desired_spread);
  const float scan_reach2 = (smax + 0.01f) * (smax + 0.01f);
  const float tip = static_cast<float>(c.tip_overshoot);
  const float tip_room = tip + 0.002f;
  const float finger_reach = static_cast<float>(c.finger_clearance + c.finger_thickness);
  const float finger_reach2 = finger_reach * finger_reach;
  const float t0 = static_cast<float>(c.theta[0]), t1 = static_cast<float>(c.theta[1]),
              t2 = static_cast<float>(c.theta[2]);

  LineBuffer b;
  for (int l = 0; l < lines.count(); ++l) {
    out.line_begin.push_back(static_cast<int32_t>(out.grasps.size()));
    const int n = lines.length(l);
    if (n < 2) continue;
    const int32_t* pix = lines.pixels(l);
    // Without a pixel a contact may lie on, a line holds no grasp.
    if (!img.item.empty() &&
        std::none_of(pix, pix + n, [&](int32_t p) { return img.item[p] != 0; }))
      continue;
    b.resize(n);
    for (int k = 0; k < n; ++k) {
      const int p = pix[k];
      b.px[k] = p;
      b.x[k] = img.xyz[3 * p];
      b.y[k] = img.xyz[3 * p + 1];
      b.z[k] = img.xyz[3 * p + 2];
      // At an occluding edge the surface normal is perpendicular to the view and
      // to the silhouette: take it from the edge map, not from the smoothed normals.
      const float* en = &edge_normals[2 * p];
      const float* nn = std::isnan(en[0]) ? &normals[3 * p] : en;
      b.nx[k] = nn[0];
      b.ny[k] = nn[1];
      b.n_along[k] = std::isnan(nn[0]) ? NAN : nn[0] * ex + nn[1] * ey;
    }
    for (int k = 0; k < n; ++k) {
      const float z = b.z[k];
      if (std::isnan(z)) continue;
      const float a = b.n_along[k];
      // Contacts only on items inside the workspace (everywhere without a table).
      const bool allowed = img.contact_allowed(b.px[k]);
      b.left[k] = allowed && !std::isnan(a) && -a >= tau;
      b.right[k] = allowed && !std::isnan(a) && a >= tau;
      // Edges are only asked of a first contact's left and a second's right.
      // NaN compares false: a hole is neither an edge nor free space.
      b.occl_left[k] = b.left[k] && k > 0 && img.edge_between(c, b.px[k], b.px[k - 1]);
      b.occl_right[k] = b.right[k] && k + 1 < n && img.edge_between(c, b.px[k], b.px[k + 1]);
      // The space outside a contact: where a finger slides down a hidden side, and
      // where it needs room beside a visible one. Only walked where it is used.
      const bool room = c.require_finger_room;
      if (b.left[k] && (room || b.occl_left[k])) {
        b.free_before[k] = free_depth(b, k, -1, finger_reach2);
        // A finger needs room outside its contact: the surface there must lie
        // beyond the fingertip. (At an occluding edge the depth jump is that room.)
        if (room && !b.occl_left[k] && b.free_before[k] < z + tip) b.left[k] = 0;
      }
      if (b.right[k] && (room || b.occl_right[k])) {
        b.free_after[k] = free_depth(b, k, +1, finger_reach2);
        if (room && !b.occl_right[k] && b.free_after[k] < z + tip) b.right[k] = 0;
      }
    }
    for (int k = 0; k < n; ++k) {
      const int blk = k / kBlock;
      if (std::isnan(b.z[k]) || b.right[k])
        b.block_stop[blk] = 1;
      else
        b.block_min[blk] = std::min(b.block_min[blk], b.z[k]);
    }

    for (int i = 0; i + 1 < n; ++i) {
      if (!b.left[i]) continue;
      const float zi = b.z[i];
      float top = zi;
      PlanarGrasp best;
      best.score = -INFINITY;
      for (int k = i + 1; k < n; ++k) {
        // Whole blocks without a contact or hole only lower the slice's top.
        while (k % kBlock == 0 && k + kBlock <= n && !b.block_stop[k / kBlock]) {
          top = std::min(top, b.block_min[k / kBlock]);
          const int last = k + kBlock - 1;
          const float rx = b.x[last] - b.x[i], ry = b.y[last] - b.y[i];
          if (zi - top > dmax || rx * rx + ry * ry > scan_reach2) {
            k = n;
            break;
          }
          k += kBlock;
        }
        if (k >= n) break;
        const float zk = b.z[k];
        if (std::isnan(zk)) break;  // no grasp across unknown space
        top = std::min(top, zk);
        if (zi - top > dmax) break;  // the slice already rises past the palm
        const float rx = b.x[k] - b.x[i], ry = b.y[k] - b.y[i];
        if (rx * rx + ry * ry > scan_reach2) break;
        if (!b.right[k]) continue;
        ++out.pairs_evaluated;
        // The fingertips reach one level: a finger sliding down a hidden side
        // stops short of what stands beside either contact (a standing
        // bottle's shoulder beside its neck is seen on one side only, the far
        // one lies in the neck's shadow).
        float level = top + ddes;
        if (b.occl_left[i]) level = std::min(level, b.free_before[i] - tip_room);
        if (b.occl_right[k]) level = std::min(level, b.free_after[k] - tip_room);
        const float zci = b.occl_left[i] ? std::max(zi, level) : zi;
        const float zcj = b.occl_right[k] ? std::max(zk, level) : zk;
        const float si = zci / zi, sj = zcj / zk;
        const float dx = b.x[k] * sj - b.x[i] * si, dy = b.y[k] * sj - b.y[i] * si;
        const float s = std::sqrt(dx * dx + dy * dy);
        if (s > smax || s < smin) continue;
        const float delta = std::max(zci, zcj) - top;
        if (delta > dmax) continue;
        // c: the gripper's closing direction, the chord perpendicular to the approach.
        const float cx = dx / s, cy = dy / s;
        const float fi = -(b.nx[i] * cx + b.ny[i] * cy);
        const float fj = b.nx[k] * cx + b.ny[k] * cy;
        const float f1 = std::min(fi, fj);
        if (f1 < tau) continue;
        const float score = t0 * f1 + t1 * fit(delta, ddes) + t2 * fit(s, sdes);
        if (score <= best.score) continue;
        best.line = l;
        best.ki = i;
        best.kj = k;
        best.pi = b.px[i];
        best.pj = b.px[k];
        best.ci = {b.x[i] * si, b.y[i] * si, zci};
        best.cj = {b.x[k] * sj, b.y[k] * sj, zcj};
        best.depth = delta;
        best.spread = s;
        best.score = score;
      }
      if (best.score > static_cast<float>(c.min_planar_score)) out.grasps.push_back(best);
    }
  }
  out.line_begin.push_back(static_cast<int32_t>(out.grasps.size()));

  std::vector<int32_t> order(out.grasps.size());
  std::iota(order.begin(), order.end(), 0);
  const size_t k = std::min<size_t>(order.size(), static_cast<size_t>(c.planar_top_k));
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int32_t a, int32_t b2) {
    if (out.grasps[a].score != out.grasps[b2].score)
      return out.grasps[a].score > out.grasps[b2].score;
    return a < b2;
  });
  order.resize(k);
  out.top = std::move(order);
  return out;
}

}  // namespace checkout::grasp_klingbeil
