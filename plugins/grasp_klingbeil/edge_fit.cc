#include "edge_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace checkout::grasp_klingbeil {
namespace {

// The horizontal (view x-y) offsets from the grasp's centre of the pixels the
// open hand must clear: higher than the fingertips, near enough to stand
// between or under the fingers, on the grasp's item.
std::vector<Eigen::Vector3d> pixels_above_tips(const PlanningImage& img, const ItemBlobs& blobs,
                                               int label, const RobustGrasp& g,
                                               const PlannerConfig& c) {
  // Depth grows downward in a top-down view: the fingertips reach past the
  // lower contact.
  const double tip = std::max(g.contact[0].z(), g.contact[1].z()) + c.tip_overshoot;
  const double reach = 0.5 * c.max_opening + c.finger_thickness + 0.01;
  const bool by_blob = blobs.known && label > 0 && blobs.label.size() == img.xyz.size() / 3;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < img.width * img.height; ++i) {
    if (by_blob && blobs.label[i] != label) continue;
    const float z = img.xyz[3 * i + 2];
    if (!(z < tip)) continue;  // NaN or below the fingertips
    // Horizontal offset from the centre; z stays the depth.
    const Eigen::Vector3d d(img.xyz[3 * i] - g.position.x(), img.xyz[3 * i + 1] - g.position.y(),
                            z);
    if (d.head<2>().squaredNorm() <= reach * reach) out.push_back(d);
  }
  return out;
}

std::array<double, 2> extent_of(const std::vector<Eigen::Vector3d>& pts,
                                const Eigen::Vector2d& closing, double half_band) {
  const Eigen::Vector2d pads(-closing.y(), closing.x());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3d& d : pts) {
    if (half_band > 0 && std::abs(d.head<2>().dot(pads)) > half_band) continue;
    const double t = d.head<2>().dot(closing);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  if (lo > hi) return {0, 0};
  return {lo, hi};
}

// Each side's median over slices `slice` wide along the pads' axis of the
// slices' extremes along `closing`; extent_of() with fewer than 3 slices.
std::array<double, 2> edge_lines_of(const std::vector<Eigen::Vector3d>& pts,
                                    const Eigen::Vector2d& closing, double half_band,
                                    double slice) {
  const Eigen::Vector2d pads(-closing.y(), closing.x());
  const int n = std::max(1, static_cast<int>(std::ceil(2 * half_band / slice)));
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> lo(n, inf), hi(n, -inf);
  for (const Eigen::Vector3d& d : pts) {
    const double s = d.head<2>().dot(pads);
    if (std::abs(s) > half_band) continue;
    const int k = std::clamp(static_cast<int>((s + half_band) / slice), 0, n - 1);
    const double t = d.head<2>().dot(closing);
    lo[k] = std::min(lo[k], t);
    hi[k] = std::max(hi[k], t);
  }
  std::vector<double> los, his;
  for (int k = 0; k < n; ++k)
    if (lo[k] <= hi[k]) {
      los.push_back(lo[k]);
      his.push_back(hi[k]);
    }
  if (los.size() < 3) return extent_of(pts, closing, half_band);
  auto median = [](std::vector<double>& v) {
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
    return v[m];
  };
  return {median(los), median(his)};
}

// The planning pixel's size at the grasp's depth.
double pixel_size(const PlanningImage& img, const RobustGrasp& g) {
  return std::max(1e-4, g.position.z() / img.intrinsics.fx);
}

// Whether the item's top is level out to both ends of the pads' strip: near
// each end (within kNear of it) something stands within max_drop of the
// strip's highest point. Depth grows downward.
bool level_to_both_edges(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector2d& closing,
                         double half_band, const std::array<double, 2>& e, double max_drop) {
  constexpr double kNear = 0.005;
  const Eigen::Vector2d pads(-closing.y(), closing.x());
  const double inf = std::numeric_limits<double>::infinity();
  double top = inf, near_lo = inf, near_hi = inf;
  for (const Eigen::Vector3d& d : pts) {
    if (std::abs(d.head<2>().dot(pads)) > half_band) continue;
    const double t = d.head<2>().dot(closing);
    top = std::min(top, d.z());
    if (t <= e[0] + kNear) near_lo = std::min(near_lo, d.z());
    if (t >= e[1] - kNear) near_hi = std::min(near_hi, d.z());
  }
  return near_lo <= top + max_drop && near_hi <= top + max_drop;
}

Eigen::Vector2d turned(const Eigen::Vector2d& v, double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

}  // namespace

std::array<double, 2> extent_across_pads(const PlanningImage& img, const ItemBlobs& blobs,
                                         int label, const RobustGrasp& g,
                                         const Eigen::Vector3d& closing, const PlannerConfig& c) {
  const std::vector<Eigen::Vector3d> pts = pixels_above_tips(img, blobs, label, g, c);
  return extent_of(pts, closing.head<2>().normalized(), 0.5 * c.pad_width);
}

std::array<double, 2> edge_lines_across_pads(const PlanningImage& img, const ItemBlobs& blobs,
                                             int label, const RobustGrasp& g,
                                             const Eigen::Vector3d& closing,
                                             const PlannerConfig& c) {
  const std::vector<Eigen::Vector3d> pts = pixels_above_tips(img, blobs, label, g, c);
  return edge_lines_of(pts, closing.head<2>().normalized(), 0.5 * c.pad_width, pixel_size(img, g));
}

bool fit_between_edges(const PlanningImage& img, const ItemBlobs& blobs, int label,
                       const PlannerConfig& c, RobustGrasp* g, EdgeMeasure measure) {
  if (c.edge_fit_clearance <= 0 || g->spread + 2 * c.edge_fit_clearance <= c.max_opening)
    return false;
  const std::vector<Eigen::Vector3d> pts = pixels_above_tips(img, blobs, label, *g, c);
  if (pts.empty()) return false;
  const Eigen::Vector2d y0 = g->rotation.col(1).head<2>().normalized();
  // The narrowest turn over the whole item; from square outward, so that of
  // equal widths the smallest turn wins.
  constexpr double kStep = 0.5;
  double best_deg = 0;
  std::array<double, 2> e = extent_of(pts, y0, 0);
  double best_width = e[1] - e[0];
  for (double a = kStep; a <= c.edge_fit_max_turn_deg + 1e-9; a += kStep)
    for (double deg : {a, -a}) {
      e = extent_of(pts, turned(y0, deg), 0);
      if (e[1] - e[0] < best_width - 1e-9) {
        best_width = e[1] - e[0];
        best_deg = deg;
      }
    }
  const Eigen::Vector2d y = turned(y0, best_deg);
  const bool lines = measure == EdgeMeasure::kEdgeLines;
  const std::array<double, 2> band =
      lines ? edge_lines_of(pts, y, 0.5 * c.pad_width, pixel_size(img, *g))
            : extent_of(pts, y, 0.5 * c.pad_width);
  if (!(band[0] < 0 && band[1] > 0)) return false;
  // A top falling away toward an edge (a lying cylinder) may bulge on out of
  // the camera's sight past where that edge was seen.
  if (!level_to_both_edges(pts, y, 0.5 * c.pad_width, band, c.edge_fit_max_drop)) return false;
  const double spread = band[1] - band[0], mid = 0.5 * (band[0] + band[1]);
  if (spread + 2 * c.edge_fit_min_room > c.max_opening) return false;
  if (std::abs(best_deg) < 0.25 && std::abs(mid) < 5e-4 && std::abs(spread - g->spread) < 5e-4)
    return false;
  RobustGrasp t = *g;
  const Eigen::Vector3d yy(y.x(), y.y(), 0);
  const Eigen::Vector3d centre = g->position + mid * yy;
  for (int side = 0; side < 2; ++side) {
    t.contact[side] = centre + (side == 0 ? -0.5 : 0.5) * spread * yy;
    t.contact[side].z() = g->contact[side].z();
  }
  t.position = 0.5 * (t.contact[0] + t.contact[1]);
  t.spread = spread;
  t.rotation.col(1) = yy;
  t.rotation.col(2) = t.rotation.col(0).cross(yy);
  *g = t;
  return true;
}

}  // namespace checkout::grasp_klingbeil
