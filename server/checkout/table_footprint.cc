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
