#include "item_blobs.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace checkout::grasp_klingbeil {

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
  int next = 0;
  for (int start = 0; start < w * h; ++start) {
    if (b.label[start] || !raised(start)) continue;
    const int id = ++next;
    queue.assign(1, start);
    b.label[start] = id;
    double area = 0;
    for (size_t q = 0; q < queue.size(); ++q) {
      const int i = queue[q], u = i % w, v = i / w;
      const double z = img.z(i);
      area += (z / fx) * (z / fy);  // the pixel's footprint at its depth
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
  }
  for (int32_t& l : b.label) l = std::max(l, 0);
  b.count = next;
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
      const double r = c.move_clearance * fx / img.z(i);
      const int ri = static_cast<int>(std::ceil(r));
      for (int dv = -ri; dv <= ri; ++dv)
        for (int du = -ri; du <= ri; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= w || vv >= h || du * du + dv * dv > r * r) continue;
          const int o = b.label[vv * w + uu];
          if (o && o != l) b.isolated[l] = b.isolated[o] = 0;
        }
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

bool on_isolated_item(const ItemBlobs& b, const PlanningImage& img, const RobustGrasp& g,
                      const PlannerConfig& c) {
  if (c.move_clearance <= 0) return true;
  if (!b.known) return false;
  const int l = blob_under(b, img, g);
  return l > 0 && b.isolated[l];
}

}  // namespace checkout::grasp_klingbeil
