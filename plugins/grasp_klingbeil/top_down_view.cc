#include "top_down_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace checkout::grasp_klingbeil {
namespace {

size_t quantile_index(const std::vector<float>& v, double q) {
  return std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
}

// The q-th quantile of v (v is reordered). With `from`, v's elements before it
// are already no greater than any after it (an earlier, lower quantile's
// nth_element), so only the rest is searched: the same value, at less cost.
float quantile(std::vector<float>& v, double q, size_t from = 0) {
  const size_t k = quantile_index(v, q);
  std::nth_element(v.begin() + static_cast<std::ptrdiff_t>(std::min(from, k)),
                   v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// std::lround for |x| < 2^31, inline: x minus its truncation is exact, so the
// half-way cases round away from zero as lround's do (a libm call per point
// otherwise, 2 % of a plan).
int round_half_away(double x) {
  int r = static_cast<int>(x);
  const double frac = x - r;
  if (frac >= 0.5) ++r;
  if (frac <= -0.5) --r;
  return r;
}

// A window wider than this (pixels) is rendered coarser instead: the planner's
// cost grows with the pixel count, and the real frame has no finer detail anyway.
constexpr int kMaxSide = 1024;
// Margin around the points' 1-99 % extent, metres.
constexpr double kMargin = 0.02;

}  // namespace

TopDownView render_top_down(const float* xyz, int width, int height,
                            const Eigen::Isometry3d& camera_pose, const Intrinsics& k,
                            const PlannerConfig& c, const Eigen::AlignedBox3d* keep,
                            double max_view_angle_deg) {
  Eigen::Vector3d x_axis = camera_pose.linear().col(0);
  x_axis.z() = 0;
  if (x_axis.norm() < 1e-6)
    throw std::invalid_argument(
        "top-down view: the camera's x axis is parallel to the table normal");
  x_axis.normalize();
  const Eigen::Vector3d z_axis = -Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R << x_axis, z_axis.cross(x_axis), z_axis;

  // Points in a frame with the virtual camera's axes and the base origin.
  const Eigen::Matrix3d to_q = R.transpose() * camera_pose.linear();
  const Eigen::Vector3d to_q_t = R.transpose() * camera_pose.translation();
  const float r2min = static_cast<float>(c.min_range * c.min_range);
  const float r2max = static_cast<float>(c.max_range * c.max_range);
  std::vector<Eigen::Vector3f> q;
  std::vector<float> ranges;
  const size_t n = static_cast<size_t>(width) * height;
  const bool drop_grazing = max_view_angle_deg < 90;
  const float min_cos = static_cast<float>(std::cos(max_view_angle_deg * 3.14159265358979 / 180.0));
  // |cos| of the angle between the view ray and the surface through the
  // neighbours 2 px away (1 when they are missing: nothing to judge by).
  auto view_cos = [&](int u, int v) {
    constexpr int s = 2;
    if (u < s || v < s || u + s >= width || v + s >= height) return 1.f;
    auto at = [&](int uu, int vv) {
      return Eigen::Map<const Eigen::Vector3f>(xyz + 3 * (static_cast<size_t>(vv) * width + uu));
    };
    const Eigen::Vector3f a = at(u + s, v) - at(u - s, v), b = at(u, v + s) - at(u, v - s);
    const Eigen::Vector3f nn = a.cross(b);
    const Eigen::Vector3f p = at(u, v);
    const float len = nn.norm() * p.norm();
    if (!(len > 0)) return 1.f;  // NaN neighbours
    return std::abs(nn.dot(p)) / len;
  };
  q.reserve(n);
  ranges.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const float* p = xyz + 3 * i;
    if (!(p[2] > 0)) continue;
    const float r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    if (r2 < r2min || r2 > r2max) continue;
    const Eigen::Vector3d pc(p[0], p[1], p[2]);
    if (keep && !keep->contains(camera_pose * pc)) continue;
    if (drop_grazing &&
        view_cos(static_cast<int>(i % width), static_cast<int>(i / width)) < min_cos)
      continue;
    q.push_back((to_q * pc + to_q_t).cast<float>());
    ranges.push_back(std::sqrt(r2));
  }
  if (q.size() < 100) throw std::invalid_argument("top-down view: fewer than 100 points in range");

  // The median range first: then its buffer is the scratch buffer of the
  // window's extent and height (exact quantiles), not a second fresh one.
  const double range = quantile(ranges, 0.5);
  std::vector<float>& scratch = ranges;
  auto quantile_of = [&](int axis, double lo, double hi, double* a, double* b) {
    for (size_t i = 0; i < q.size(); ++i) scratch[i] = q[i][axis];
    *a = quantile(scratch, lo);
    if (b) *b = quantile(scratch, hi, quantile_index(scratch, lo) + 1);
  };
  double x0, x1, y0, y1, z_median;
  quantile_of(0, 0.01, 0.99, &x0, &x1);
  quantile_of(1, 0.01, 0.99, &y0, &y1);
  quantile_of(2, 0.5, 0, &z_median, nullptr);
  x0 -= kMargin;
  x1 += kMargin;
  y0 -= kMargin;
  y1 += kMargin;
  // q.z grows downward; the camera sits `range` above the median surface.
  const double cam_z = z_median - range;
  const double pitch = std::max({range / k.fx, (x1 - x0) / kMaxSide, (y1 - y0) / kMaxSide});

  TopDownView view;
  view.width = std::max(16, static_cast<int>(std::ceil((x1 - x0) / pitch)));
  view.height = std::max(16, static_cast<int>(std::ceil((y1 - y0) / pitch)));
  const double f = range / pitch;
  view.intrinsics = {f, f, 0.5 * (view.width - 1), 0.5 * (view.height - 1)};
  const Eigen::Vector3d cam_q(0.5 * (x0 + x1), 0.5 * (y0 + y1), cam_z);
  view.pose.linear() = R;
  view.pose.translation() = R * cam_q;

  const int w = view.width, h = view.height;
  view.depth.assign(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  const Intrinsics& vk = view.intrinsics;
  for (const Eigen::Vector3f& p : q) {
    const double d = p.z() - cam_z;
    if (d <= 0) continue;
    const double u = vk.fx * (p.x() - cam_q.x()) / d + vk.cx;
    const double v = vk.fy * (p.y() - cam_q.y()) / d + vk.cy;
    // Nearest pixel; far outside (or NaN) is dropped before rounding.
    if (!(u > -1.0 && v > -1.0 && u < w + 1.0 && v < h + 1.0)) continue;
    const int uu = round_half_away(u), vv = round_half_away(v);
    if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
    float& z = view.depth[static_cast<size_t>(vv) * w + uu];
    if (std::isinf(z)) ++view.seen_pixels;
    z = std::min(z, static_cast<float>(d));
  }
  return view;
}

Eigen::Vector3f TopDownView::point(int u, int row) const {
  const float z = depth[static_cast<size_t>(row) * width + u];
  if (!std::isfinite(z)) return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return {static_cast<float>((u - intrinsics.cx) / intrinsics.fx) * z,
          static_cast<float>((row - intrinsics.cy) / intrinsics.fy) * z, z};
}

int drop_see_through(PlanningImage& img, const PlannerConfig& c) {
  const int w = img.width, h = img.height;
  std::vector<int> drop;
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const int i = v * w + u;
      if (!img.valid(i)) continue;
      const float z = img.z(i);
      int nearer = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int j = i + dv * w + du;
          if (j == i || !img.valid(j)) continue;
          const float zj = img.z(j);
          nearer += z - zj > PlanningImage::edge_jump(c, zj);
        }
      if (nearer >= 6) drop.push_back(i);
    }
  // Decided on the image as it was, then applied: a hole three pixels across
  // keeps its floor (no pixel of it has 6 nearer neighbours).
  for (int i : drop) {
    for (int a = 0; a < 3; ++a) img.xyz[3 * i + a] = std::numeric_limits<float>::quiet_NaN();
    img.source[i] = -1;
  }
  return static_cast<int>(drop.size());
}

void widen_toward_unseen(const PlanningImage& img, const PlannerConfig& c, RobustGrasp* g) {
  const Intrinsics& k = img.intrinsics;
  const Eigen::Vector3d closing = g->rotation.col(1);
  bool widened = false;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d out = side == 0 ? -closing : closing;
    const Eigen::Vector3d& p = g->contact[side];
    // Unmeasured from within a planning pixel of the contact on, for the whole
    // margin: a shadow, not the sliver a straight wall hides by perspective.
    const double pixel = p.z() / k.fx;
    bool unseen = false;
    double run_start = -1;
    for (double t = 0.5 * pixel; t <= 2 * pixel + c.unseen_contact_margin; t += 0.5 * pixel) {
      const Eigen::Vector3d q = p + t * out;
      const int u = static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy));
      if (u < 0 || v < 0 || u >= img.width || v >= img.height) break;
      const bool measured = img.source[static_cast<size_t>(v) * img.width + u] >= 0;
      if (run_start < 0) {
        if (measured && t > 1.5 * pixel) break;
        if (!measured) run_start = t;
      } else if (measured) {
        break;
      }
      if (run_start >= 0 && t - run_start >= c.unseen_contact_margin) {
        unseen = true;
        break;
      }
    }
    if (!unseen) continue;
    const double room = std::max(0.0, std::min(c.unseen_contact_margin, c.max_spread - g->spread));
    g->contact[side] += room * out;
    g->spread += room;
    widened = widened || room > 0;
  }
  if (widened) g->position = 0.5 * (g->contact[0] + g->contact[1]);
}

double weight_offset(const PlanningImage& img, const RobustGrasp& g) {
  const Intrinsics& k = img.intrinsics;
  const int w = img.width, h = img.height;
  const double level = g.position.z();
  auto pixel_of = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector2i(static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx)),
                           static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy)));
  };
  // Above the contacts' level (depth grows downward).
  auto above = [&](int u, int v) {
    const float z = img.z(v * w + u);
    return !std::isnan(z) && z < level;
  };
  // The item: pixels above the contacts' level connected to the stretch between
  // the contacts, within kReach of the grasp.
  constexpr double kReach = 0.3;
  const double reach_px = kReach * k.fx / level;
  const Eigen::Vector2i centre = pixel_of(g.position);
  std::vector<uint8_t> seen(static_cast<size_t>(w) * h, 0);
  std::vector<int> queue;
  const Eigen::Vector2i a = pixel_of(g.contact[0]), b = pixel_of(g.contact[1]);
  const int n = std::max({1, std::abs(b.x() - a.x()), std::abs(b.y() - a.y())});
  for (int s = 0; s <= n; ++s) {
    const int u = a.x() + (b.x() - a.x()) * s / n, v = a.y() + (b.y() - a.y()) * s / n;
    if (u < 0 || v < 0 || u >= w || v >= h || seen[v * w + u] || !above(u, v)) continue;
    seen[v * w + u] = 1;
    queue.push_back(v * w + u);
  }
  // Each pixel weighs its height above the contacts: the item's volume there if
  // its hidden lower half mirrors the seen upper one. Pixels the camera never
  // measured (hole-filled: the shadow behind an item's far end) join the item
  // but weigh nothing: a lying tube pointing away from the camera has its
  // shadow behind one end only, which pulled the estimate 15-20 mm that way.
  const Eigen::Vector3d axis = g.rotation.col(2);  // the pads' width axis
  double mass = 0, moment = 0;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q], u = i % w, v = i / w;
    const Eigen::Vector3d p(img.xyz[3 * i], img.xyz[3 * i + 1], img.xyz[3 * i + 2]);
    const double weight = img.source[i] >= 0 ? level - p.z() : 0.0;
    mass += weight;
    moment += weight * (p - g.position).dot(axis);
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= w || vv >= h || seen[vv * w + uu]) continue;
        if (std::hypot(uu - centre.x(), vv - centre.y()) > reach_px) continue;
        seen[vv * w + uu] = 1;
        if (above(uu, vv)) queue.push_back(vv * w + uu);
      }
  }
  return mass > 0 ? moment / mass : 0.0;
}

double centre_offset(const PlanningImage& img, const RobustGrasp& g) {
  return std::abs(weight_offset(img, g));
}

namespace {

// How far the item reaches from the grasp's centre along -closing and +closing
// at the contacts' level (the surface above them, gaps of a pixel crossed).
std::array<double, 2> reach_across(const PlanningImage& img, const RobustGrasp& g,
                                   const Eigen::Vector3d& closing) {
  const Intrinsics& k = img.intrinsics;
  const double level = g.position.z();
  const double step = 0.5 * level / k.fx;
  std::array<double, 2> out{0, 0};
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    double reach = 0;
    int misses = 0;
    for (double t = step; t <= 0.5 * g.spread + 0.03; t += step) {
      const Eigen::Vector3d q = g.position + sign * t * closing;
      const int u = static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy));
      if (u < 0 || v < 0 || u >= img.width || v >= img.height) break;
      const float z = img.z(v * img.width + u);
      if (!std::isnan(z) && z < level) {
        reach = t;
        misses = 0;
      } else if (++misses > 2) {
        break;
      }
    }
    out[side] = reach;
  }
  return out;
}

}  // namespace

double width_across(const PlanningImage& img, const RobustGrasp& g) {
  const std::array<double, 2> r = reach_across(img, g, g.rotation.col(1));
  return r[0] + r[1];
}

bool align_closing(const PlanningImage& img, const PlannerConfig& c, RobustGrasp* g,
                   const Eigen::Vector2d* across) {
  const Eigen::Vector3d x = g->rotation.col(0), y = g->rotation.col(1);
  constexpr double kStepDeg = 1.5, kMaxDeg = 35.0;
  double best_width = width_across(img, *g), best_deg = 0;
  if (across) {
    // The signed turn about the approach (x, the view's optical axis) that
    // brings y onto the line of `across`.
    const Eigen::Vector3d t = Eigen::Vector3d(across->x(), across->y(), 0).normalized();
    double deg = std::atan2(y.cross(t).dot(x), y.dot(t)) * 180.0 / std::numbers::pi;
    if (deg > 90) deg -= 180;
    if (deg < -90) deg += 180;
    if (std::abs(deg) > kMaxDeg || std::abs(deg) < 0.5 * kStepDeg) return false;
    best_deg = deg;
  }
  for (double deg = -kMaxDeg; !across && deg <= kMaxDeg + 1e-9; deg += kStepDeg) {
    const Eigen::Vector3d yy = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, x) * y;
    const std::array<double, 2> r = reach_across(img, *g, yy);
    if (r[0] > 0 && r[1] > 0 && r[0] + r[1] < best_width - 1e-9) {
      best_width = r[0] + r[1];
      best_deg = deg;
    }
  }
  if (best_deg == 0) return false;
  // Each contact keeps its distance beyond the item's edge (slid fingers, room
  // beside unseen flanks).
  const std::array<double, 2> before = reach_across(img, *g, y);
  const Eigen::Vector3d yy = Eigen::AngleAxisd(best_deg * std::numbers::pi / 180.0, x) * y;
  const std::array<double, 2> after = reach_across(img, *g, yy);
  RobustGrasp t = *g;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    const double beyond =
        std::max(0.0, sign * (g->contact[side] - g->position).dot(y) - before[side]);
    t.contact[side] = g->position + sign * (after[side] + beyond) * yy;
    t.contact[side].z() = g->contact[side].z();
  }
  t.spread = (t.contact[1] - t.contact[0]).head<2>().norm();
  if (t.spread > c.max_spread) return false;
  t.position = 0.5 * (t.contact[0] + t.contact[1]);
  t.rotation.col(1) = yy;
  t.rotation.col(2) = x.cross(yy);
  *g = t;
  return true;
}

bool slide_to_weight(const PlanningImage& img, const PlannerConfig& c, RobustGrasp* g) {
  const double d = weight_offset(img, *g);
  if (std::abs(d) < 1e-3) return false;  // within a millimetre already
  RobustGrasp t = *g;
  const Eigen::Vector3d shift = d * g->rotation.col(2);
  t.position += shift;
  for (Eigen::Vector3d& p : t.contact) p += shift;
  if (std::abs(width_across(img, t) - width_across(img, *g)) > c.similar_spread_tolerance)
    return false;
  *g = t;
  return true;
}

}  // namespace checkout::grasp_klingbeil
