#include "planar_grasps.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace checkout::grasp_klingbeil {
namespace {

// One line gathered into contiguous arrays: the inner loop runs over these.
struct LineBuffer {
  std::vector<float> x, y, z, bg;  // bg: background depth beside an occluding edge
  std::vector<float> n_along;      // normal . e (e = walk direction, perpendicular to the axis)
  std::vector<uint8_t> left, right, occl_left, occl_right;
  std::vector<int32_t> px;
  void resize(int n) {
    for (auto* v : {&x, &y, &z, &bg, &n_along}) v->assign(n, 0.f);
    for (auto* v : {&left, &right, &occl_left, &occl_right}) v->assign(n, 0);
    px.assign(n, 0);
  }
};

float fit(float value, float desired) {
  if (!(value > 0)) return 0.f;
  return std::min(value / desired, desired / value);
}

}  // namespace

AnglePlanarGrasps find_planar_grasps(const PlanningImage& img, const std::vector<float>& normals,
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
  const float tip_room = static_cast<float>(c.tip_overshoot) + 0.002f;
  const float t0 = static_cast<float>(c.theta[0]), t1 = static_cast<float>(c.theta[1]),
              t2 = static_cast<float>(c.theta[2]);

  LineBuffer b;
  for (int l = 0; l < lines.count(); ++l) {
    out.line_begin.push_back(static_cast<int32_t>(out.grasps.size()));
    const int n = lines.length(l);
    if (n < 2) continue;
    const int32_t* pix = lines.pixels(l);
    b.resize(n);
    for (int k = 0; k < n; ++k) {
      const int p = pix[k];
      b.px[k] = p;
      b.x[k] = img.xyz[3 * p];
      b.y[k] = img.xyz[3 * p + 1];
      b.z[k] = img.xyz[3 * p + 2];
      const float* nn = &normals[3 * p];
      b.n_along[k] = std::isnan(nn[0]) ? NAN : nn[0] * ex + nn[1] * ey;
    }
    for (int k = 0; k < n; ++k) {
      const float z = b.z[k];
      if (std::isnan(z)) continue;
      const float jump = PlanningImage::edge_jump(c, z);
      if (k > 0 && b.z[k - 1] - z > jump) {  // NaN compares false: a hole is no edge
        b.occl_left[k] = 1;
        b.bg[k] = b.z[k - 1];
      }
      if (k + 1 < n && b.z[k + 1] - z > jump) {
        b.occl_right[k] = 1;
        b.bg[k] = b.occl_left[k] ? std::min(b.bg[k], b.z[k + 1]) : b.z[k + 1];
      }
      const float a = b.n_along[k];
      b.left[k] = b.occl_left[k] || (!std::isnan(a) && -a >= tau);
      b.right[k] = b.occl_right[k] || (!std::isnan(a) && a >= tau);
    }

    for (int i = 0; i + 1 < n; ++i) {
      if (!b.left[i]) continue;
      const float zi = b.z[i];
      const float* ni = &normals[3 * b.px[i]];
      float top = zi;
      PlanarGrasp best;
      best.score = -INFINITY;
      for (int k = i + 1; k < n; ++k) {
        const float zk = b.z[k];
        if (std::isnan(zk)) break;  // no grasp across unknown space
        top = std::min(top, zk);
        if (zi - top > dmax) break;  // the slice already rises past the palm
        const float rx = b.x[k] - b.x[i], ry = b.y[k] - b.y[i];
        if (rx * rx + ry * ry > scan_reach2) break;
        if (!b.right[k]) continue;
        ++out.pairs_evaluated;
        const float zci = b.occl_left[i] ? std::max(zi, std::min(top + ddes, b.bg[i] - tip_room)) : zi;
        const float zcj = b.occl_right[k] ? std::max(zk, std::min(top + ddes, b.bg[k] - tip_room)) : zk;
        const float si = zci / zi, sj = zcj / zk;
        const float dx = b.x[k] * sj - b.x[i] * si, dy = b.y[k] * sj - b.y[i] * si;
        const float s = std::sqrt(dx * dx + dy * dy);
        if (s > smax || s < smin) continue;
        const float delta = std::max(zci, zcj) - top;
        if (delta > dmax) continue;
        const float cx = dx / s, cy = dy / s;
        float fi, fj;
        if (b.occl_left[i]) {
          fi = cx * ex + cy * ey;
        } else {
          fi = -(ni[0] * cx + ni[1] * cy);
        }
        if (b.occl_right[k]) {
          fj = cx * ex + cy * ey;
        } else {
          const float* nk = &normals[3 * b.px[k]];
          fj = nk[0] * cx + nk[1] * cy;
        }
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
    if (out.grasps[a].score != out.grasps[b2].score) return out.grasps[a].score > out.grasps[b2].score;
    return a < b2;
  });
  order.resize(k);
  out.top = std::move(order);
  return out;
}

}  // namespace checkout::grasp_klingbeil
