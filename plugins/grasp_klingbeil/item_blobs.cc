#include "item_blobs.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace checkout::grasp_klingbeil {

namespace {

// Whether every pixel strictly between pixels i and j (a straight pixel line)
// that belongs to neither blob la nor lb was never measured (source < 0).
bool bridged_by_unseen(const PlanningImage& img, const std::vector<int32_t>& label, int i, int j,
                       int la, int lb) {
  const int w = img.width, ua = i % w, va = i / w, ub = j % w, vb = j / w;
  const int n = std::max({1, std::abs(ub - ua), std::abs(vb - va)});
  for (int s = 1; s < n; ++s) {
    const int q = (va + (vb - va) * s / n) * w + ua + (ub - ua) * s / n;
    if (label[q] == la || label[q] == lb) continue;
    if (img.source[q] >= 0) return false;
  }
  return true;
}

// Calls f(j) for each pixel j within `clearance` (m, in pixels at pixel i's
// depth) of pixel i, inside the image.
template <class F>
void for_each_within(const PlanningImage& img, int i, double clearance, F&& f) {
  const int w = img.width, h = img.height, u = i % w, v = i / w;
  const double r = clearance * img.intrinsics.fx / img.z(i);
  const int ri = static_cast<int>(std::ceil(r));
  for (int dv = -ri; dv <= ri; ++dv)
    for (int du = -ri; du <= ri; ++du) {
      const int uu = u + du, vv = v + dv;
      if (uu < 0 || vv < 0 || uu >= w || vv >= h || du * du + dv * dv > r * r) continue;
      f(vv * w + uu);
    }
}

// A small blob within move_clearance of another, with only never-measured
// pixels between them, is a part of it: a lying bottle's neck seen apart from
// its body across a hole of the view (robot_sim: 4-14 cm^2, 5-17 mm away, in
// about 1 of 8 single soda-bottle scenes). Neighbours have seen table between
// them. Merges such blobs (renumbering 1..count) and their moments.
void merge_parts(const PlanningImage& img, const PlannerConfig& c, ItemBlobs* b,
                 const std::vector<double>& areas) {
  const int w = img.width, h = img.height, n = b->count;
  std::vector<int> root(static_cast<size_t>(n) + 1);
  for (int l = 0; l <= n; ++l) root[l] = l;
  auto find = [&](int l) {
    while (root[l] != l) l = root[l] = root[root[l]];
    return l;
  };
  for (int i = 0; i < w * h; ++i) {
    const int l = b->label[i];
    if (!l || areas[l] >= c.max_part_area) continue;
    for_each_within(img, i, c.move_clearance, [&](int j) {
      const int o = b->label[j];
      if (!o || o == l || find(o) == find(l)) return;
      if (bridged_by_unseen(img, b->label, i, j, l, o)) root[find(l)] = find(o);
    });
  }
  std::vector<int> renumber(static_cast<size_t>(n) + 1, 0);
  int count = 0;
  for (int l = 1; l <= n; ++l)
    if (find(l) == l) renumber[l] = ++count;
  std::vector<std::array<double, 6>> moments(static_cast<size_t>(count) + 1,
                                             std::array<double, 6>{});
  for (int l = 1; l <= n; ++l)
    for (int k = 0; k < 6; ++k) moments[renumber[find(l)]][k] += b->moments[l][k];
  for (int32_t& l : b->label)
    if (l) l = renumber[find(l)];
  b->moments = std::move(moments);
  b->count = count;
}

}  // namespace

ItemBlobs find_item_blobs(const PlanningImage& img, const PlannerConfig& c) {
  ItemBlobs b;
  if (!img.has_plane()) return b;
  b.known = true;
  const int w = img.width, h = img.height;
  const double fx = img.intrinsics.fx, fy = img.intrinsics.fy;
  auto raised = [&](int i) {
    return img.valid(i) && img.height_above_table(i) >= static_cast<float>(c.min_item_height);
  };
  b.label.assign(static_cast<size_t>(w) * h, 0);
  std::vector<int32_t> queue;
  std::vector<double> areas(1, 0.0);
  int next = 0;
  for (int start = 0; start < w * h; ++start) {
    if (b.label[start] || !raised(start)) continue;
    const int id = ++next;
    queue.assign(1, start);
    b.label[start] = id;
    double area = 0;
    std::array<double, 6> m{};
    for (size_t q = 0; q < queue.size(); ++q) {
      const int i = queue[q], u = i % w, v = i / w;
      const double z = img.z(i);
      area += (z / fx) * (z / fy);  // the pixel's footprint at its depth
      const double x = img.xyz[3 * i], y = img.xyz[3 * i + 1];
      m[0] += 1;
      m[1] += x;
      m[2] += y;
      m[3] += x * x;
      m[4] += y * y;
      m[5] += x * y;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
          const int j = vv * w + uu;
          if (b.label[j] || !raised(j)) continue;
          b.label[j] = id;
          queue.push_back(j);
        }
    }
    if (area < c.min_blob_area) {
      // A speck: cleared after the whole image is labelled (-1 keeps it
      // from being visited again).
      for (int i : queue) b.label[i] = -1;
      --next;
      continue;
    }
    b.moments.resize(static_cast<size_t>(id) + 1);
    b.moments[id] = m;
    areas.resize(static_cast<size_t>(id) + 1);
    areas[id] = area;
  }
  b.moments.resize(static_cast<size_t>(next) + 1);
  areas.resize(static_cast<size_t>(next) + 1);
  for (int32_t& l : b.label) l = std::max(l, 0);
  b.count = next;
  if (c.max_part_area > 0 && next >= 2) merge_parts(img, c, &b, areas);
  b.isolated.assign(static_cast<size_t>(next) + 1, 1);
  if (c.move_clearance <= 0 || next < 2) return b;
  // Only a blob's outline can be nearest to another blob: from each outline
  // pixel, look within the clearance (in pixels at its depth).
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u, l = b.label[i];
      if (!l) continue;
      bool outline = false;
      for (int k = 0; k < 4 && !outline; ++k) {
        const int uu = u + (k == 0) - (k == 1), vv = v + (k == 2) - (k == 3);
        outline = uu < 0 || vv < 0 || uu >= w || vv >= h || b.label[vv * w + uu] != l;
      }
      if (!outline) continue;
      for_each_within(img, i, c.move_clearance, [&](int j) {
        const int o = b.label[j];
        if (o && o != l) b.isolated[l] = b.isolated[o] = 0;
      });
    }
  return b;
}

int blob_under(const ItemBlobs& b, const PlanningImage& img, const RobustGrasp& g) {
  if (b.label.empty()) return 0;
  const Intrinsics& k = img.intrinsics;
  auto pixel_of = [&](const Eigen::Vector3d& q, int* u, int* v) {
    *u = static_cast<int>(std::lround(k.fx * q.x() / q.z() + k.cx));
    *v = static_cast<int>(std::lround(k.fy * q.y() / q.z() + k.cy));
  };
  int ua, va, ub, vb;
  pixel_of(g.contact[0], &ua, &va);
  pixel_of(g.contact[1], &ub, &vb);
  const int n = std::max({1, std::abs(ub - ua), std::abs(vb - va)});
  std::map<int, int> votes;
  for (int s = 0; s <= n; ++s) {
    const int u = ua + (ub - ua) * s / n, v = va + (vb - va) * s / n;
    if (u < 0 || v < 0 || u >= img.width || v >= img.height) continue;
    if (const int l = b.label[static_cast<size_t>(v) * img.width + u]) ++votes[l];
  }
  int best = 0, most = 0;
  for (const auto& [l, count] : votes)
    if (count > most) {
      best = l;
      most = count;
    }
  return best;
}

std::optional<Eigen::Vector2d> long_axis(const ItemBlobs& b, int l, const PlannerConfig& c) {
  if (c.long_item_axis_ratio <= 0) return std::nullopt;
  const std::array<double, 6>& m = b.moments[l];
  if (m[0] < 3) return std::nullopt;
  const double mx = m[1] / m[0], my = m[2] / m[0];
  const double cxx = m[3] / m[0] - mx * mx, cyy = m[4] / m[0] - my * my,
               cxy = m[5] / m[0] - mx * my;
  const double mean = 0.5 * (cxx + cyy),
               d = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  const double major = mean + d, minor = mean - d;
  if (!(minor > 0) || major < c.long_item_axis_ratio * c.long_item_axis_ratio * minor)
    return std::nullopt;
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  return Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

bool on_isolated_item(const ItemBlobs& b, const PlanningImage& img, const RobustGrasp& g,
                      const PlannerConfig& c) {
  if (c.move_clearance <= 0) return true;
  if (!b.known) return false;
  const int l = blob_under(b, img, g);
  return l > 0 && b.isolated[l];
}

}  // namespace checkout::grasp_klingbeil
