#include "checkout/table_footprint.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>

namespace checkout::runner {

int covered_cells(std::span<const TableBlob> blobs, double cell_m) {
  if (!(cell_m > 0)) throw std::logic_error("covered_cells: cell_m must be > 0");
  std::vector<int64_t> cells;
  for (const TableBlob& b : blobs)
    for (const auto& p : b.points) {
      const auto ix = static_cast<int64_t>(std::floor(p[0] / cell_m));
      const auto iy = static_cast<int64_t>(std::floor(p[1] / cell_m));
      cells.push_back(ix * (int64_t{1} << 32) + iy);
    }
  std::sort(cells.begin(), cells.end());
  return static_cast<int>(std::unique(cells.begin(), cells.end()) - cells.begin());
}

double covered_volume(std::span<const TableBlob> blobs, double cell_m) {
  if (!(cell_m > 0)) throw std::logic_error("covered_volume: cell_m must be > 0");
  std::vector<std::pair<int64_t, float>> cells;
  for (const TableBlob& b : blobs)
    for (const auto& p : b.points) {
      const auto ix = static_cast<int64_t>(std::floor(p[0] / cell_m));
      const auto iy = static_cast<int64_t>(std::floor(p[1] / cell_m));
      cells.emplace_back(ix * (int64_t{1} << 32) + iy, p[2]);
    }
  std::sort(cells.begin(), cells.end());
  double sum = 0;
  for (size_t i = 0; i < cells.size(); ++i)
    if (i + 1 == cells.size() || cells[i + 1].first != cells[i].first) sum += cells[i].second;
  return sum * cell_m * cell_m;
}

double largest_face_cells(const std::array<double, 3>& sides_m, double cell_m) {
  if (!(cell_m > 0)) throw std::logic_error("largest_face_cells: cell_m must be > 0");
  std::array<double, 3> s = sides_m;
  std::sort(s.begin(), s.end(), std::greater<>());
  // A cell counts when its square meets the face: the face grown by the square.
  // Turned by t, that adds c (a + b)(|cos t| + |sin t|) + c^2, most at 45 deg.
  const double a = s[0], b = s[1], c = cell_m;
  return (a * b + std::sqrt(2.0) * c * (a + b) + c * c) / (c * c);
}

bool GraspReach::beyond(double px, double py) const {
  return std::hypot(px - x, py - y) > radius_m;
}

GraspReach pack_reach(const checkout_grasp& g, const std::array<double, 3>& sides_m,
                      double margin_m) {
  std::array<double, 3> s = sides_m;
  std::sort(s.begin(), s.end(), std::greater<>());
  return {g.pose.position[0], g.pose.position[1], std::hypot(s[0], s[1] / 2) + margin_m};
}

std::vector<CellTop> cell_tops(std::span<const TableBlob> blobs, double cell_m) {
  if (!(cell_m > 0)) throw std::logic_error("cell_tops: cell_m must be > 0");
  std::vector<CellTop> cells;
  for (const TableBlob& b : blobs)
    for (const auto& p : b.points)
      cells.push_back({static_cast<int>(std::floor(p[0] / cell_m)),
                       static_cast<int>(std::floor(p[1] / cell_m)), p[2]});
  // Highest first within a cell, so that unique keeps it.
  std::sort(cells.begin(), cells.end(), [](const CellTop& a, const CellTop& b) {
    return a.ix != b.ix ? a.ix < b.ix : a.iy != b.iy ? a.iy < b.iy : a.top > b.top;
  });
  cells.erase(
      std::unique(cells.begin(), cells.end(),
                  [](const CellTop& a, const CellTop& b) { return a.ix == b.ix && a.iy == b.iy; }),
      cells.end());
  return cells;
}

FarChange far_change(const std::vector<CellTop>& before, const std::vector<CellTop>& now,
                     const GraspReach& reach, double cell_m) {
  if (!(cell_m > 0)) throw std::logic_error("far_change: cell_m must be > 0");
  const auto far = [&](const CellTop& c) {
    return reach.beyond((c.ix + 0.5) * cell_m, (c.iy + 0.5) * cell_m);
  };
  const auto less = [](const CellTop& a, const CellTop& b) {
    return a.ix != b.ix ? a.ix < b.ix : a.iy < b.iy;
  };
  FarChange f;
  int gone = 0, added = 0;
  double lost = 0, gained = 0;  // m of height
  // A merge of the two sorted lists: a cell in one only, or in both.
  size_t i = 0, j = 0;
  while (i < before.size() || j < now.size()) {
    const bool in_before = i < before.size() && (j == now.size() || !less(now[j], before[i]));
    const bool in_now = j < now.size() && (i == before.size() || !less(before[i], now[j]));
    const float hb = in_before ? before[i].top : 0, hn = in_now ? now[j].top : 0;
    const CellTop& c = in_before ? before[i] : now[j];
    if (in_before && !in_now && far(c)) ++gone;
    if (in_now && !in_before) ++added;
    if (hb > hn && far(c)) lost += hb - hn;
    if (hn > hb) gained += hn - hb;
    if (in_before) ++i;
    if (in_now) ++j;
  }
  const double a = cell_m * cell_m;
  f.gone_m2 = gone * a;
  f.new_m2 = added * a;
  f.lost_m3 = lost * a;
  f.gained_m3 = gained * a;
  return f;
}

int nearest_blob(const std::vector<TableBlob>& blobs, double x, double y) {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < blobs.size(); ++i)
    for (const auto& p : blobs[i].points) {
      const double d2 = (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y);
      if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(i);
    }
  return best;
}

}  // namespace checkout::runner
