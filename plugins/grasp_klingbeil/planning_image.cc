#include "planning_image.h"

#include <limits>
#include <stdexcept>

namespace checkout::grasp_klingbeil {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void set_from_depth(PlanningImage& img, int u, int v, float z) {
  const Intrinsics& k = img.intrinsics;
  float* p = &img.xyz[3 * (v * img.width + u)];
  p[0] = static_cast<float>((u - k.cx) / k.fx) * z;
  p[1] = static_cast<float>((v - k.cy) / k.fy) * z;
  p[2] = z;
}

// Fills the NaN runs of one line of pixels (indices first + t * step). Reads the
// depths in `src` and writes filled points into `img`, so a row pass does not feed
// on its own output.
int fill_line(PlanningImage& img, const std::vector<float>& src_z, int first, int step, int count,
              int max_hole, const PlannerConfig& c) {
  int filled = 0;
  int last_valid = -1;
  for (int t = 0; t < count; ++t) {
    const int i = first + t * step;
    if (std::isnan(src_z[i])) continue;
    const int gap = t - last_valid - 1;
    if (last_valid >= 0 && gap > 0 && gap <= max_hole) {
      const int ia = first + last_valid * step;
      const float za = src_z[ia];
      const float zb = src_z[i];
      bool same_surface = std::abs(za - zb) <= PlanningImage::edge_jump(c, std::max(za, zb));
      // A thin item and the table beside it are two surfaces: no bridge between them.
      if (same_surface && img.has_plane())
        same_surface = !img.edge_between(c, ia, i) && !img.edge_between(c, i, ia);
      for (int g = 1; g <= gap; ++g) {
        const int k = first + (last_valid + g) * step;
        const float a = static_cast<float>(g) / static_cast<float>(gap + 1);
        const float z = same_surface ? za + a * (zb - za) : std::max(za, zb);
        set_from_depth(img, k % img.width, k / img.width, z);
        ++filled;
      }
    }
    last_valid = t;
  }
  return filled;
}

}  // namespace

namespace {

// The reduction of make_planning_image over any organized source: point(i, out)
// writes the full-resolution pixel i's point and returns false where there is none.
template <class PointAt>
PlanningImage reduce(int width, int height, const Intrinsics& k, const PlannerConfig& c,
                     PointAt&& point) {
  const int f = c.downsample;
  PlanningImage img;
  img.scale = f;
  img.full_width = width;
  img.full_height = height;
  img.width = width / f;
  img.height = height / f;
  if (img.width < 3 || img.height < 3) throw std::invalid_argument("depth frame too small");
  img.intrinsics = {k.fx / f, k.fy / f, (k.cx - 0.5 * (f - 1)) / f, (k.cy - 0.5 * (f - 1)) / f};
  const size_t n = static_cast<size_t>(img.width) * img.height;
  img.xyz.assign(3 * n, kNaN);
  img.source.assign(n, -1);
  const float r2min = static_cast<float>(c.min_range * c.min_range);
  const float r2max = static_cast<float>(c.max_range * c.max_range);
  size_t valid = 0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      int best = -1;
      float best_z = std::numeric_limits<float>::infinity();
      float best_p[3];
      for (int dv = 0; dv < f; ++dv) {
        for (int du = 0; du < f; ++du) {
          const int j = (v * f + dv) * width + u * f + du;
          float p[3];
          if (!point(j, p) || !(p[2] > 0)) continue;  // NaN or behind the camera
          const float r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
          if (r2 < r2min || r2 > r2max || p[2] >= best_z) continue;
          best_z = p[2];
          best = j;
          for (int a = 0; a < 3; ++a) best_p[a] = p[a];
        }
      }
      if (best < 0) continue;
      const size_t i = static_cast<size_t>(v) * img.width + u;
      img.source[i] = best;
      for (int a = 0; a < 3; ++a) img.xyz[3 * i + a] = best_p[a];
      ++valid;
    }
  }
  if (valid == 0) throw std::invalid_argument("depth frame has no valid depth in range");
  return img;
}

}  // namespace

PlanningImage make_planning_image(const float* xyz, int width, int height, const Intrinsics& k,
                                  const PlannerConfig& c) {
  return reduce(width, height, k, c, [xyz](int j, float* p) {
    for (int a = 0; a < 3; ++a) p[a] = xyz[3 * static_cast<size_t>(j) + a];
    return true;
  });
}

PlanningImage make_planning_image_from_depth(const float* depth, int width, int height,
                                             const Intrinsics& k, const PlannerConfig& c) {
  return reduce(width, height, k, c, [&](int j, float* p) {
    const float z = depth[j];
    if (!std::isfinite(z)) return false;
    const int u = j % width, v = j / width;
    p[0] = static_cast<float>((u - k.cx) / k.fx) * z;
    p[1] = static_cast<float>((v - k.cy) / k.fy) * z;
    p[2] = z;
    return true;
  });
}

int densify(PlanningImage& img, const PlannerConfig& c) {
  const int max_hole = c.max_hole_px / img.scale;
  if (max_hole <= 0) return 0;
  const int n = img.width * img.height;
  std::vector<float> z(n);
  for (int i = 0; i < n; ++i) z[i] = img.xyz[3 * i + 2];
  int filled = 0;
  for (int v = 0; v < img.height; ++v)
    filled += fill_line(img, z, v * img.width, 1, img.width, max_hole, c);
  // Columns see the original depths plus the row fills.
  for (int i = 0; i < n; ++i) z[i] = img.xyz[3 * i + 2];
  for (int u = 0; u < img.width; ++u)
    filled += fill_line(img, z, u, img.width, img.height, max_hole, c);
  return filled;
}

std::vector<float> occluding_edge_normals(const PlanningImage& img, const PlannerConfig& c) {
  const int w = img.width, h = img.height;
  std::vector<float> out(2 * static_cast<size_t>(w) * h, kNaN);
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const int i = v * w + u;
      const float z = img.z(i);
      if (std::isnan(z)) continue;
      float su = 0, sv = 0;
      int n = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          if (img.edge_between(c, i, i + dv * w + du)) {  // NaN neighbours are no edge
            const float len = (du != 0 && dv != 0) ? 1.41421356f : 1.f;
            su += du / len;
            sv += dv / len;
            ++n;
          }
        }
      if (n == 0) continue;
      // Image direction -> camera direction perpendicular to the optical axis.
      const float x = static_cast<float>(su / img.intrinsics.fx),
                  y = static_cast<float>(sv / img.intrinsics.fy);
      const float len = std::hypot(x, y);
      if (len < 1e-12f) continue;
      out[2 * i] = x / len;
      out[2 * i + 1] = y / len;
    }
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
