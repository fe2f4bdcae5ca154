#include "surface_normals.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace checkout::grasp_klingbeil {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Summed-area table of the finite depths (double sums, counts), (w+1) x (h+1),
// accumulated in the order PCL's IntegralImage2D uses, so the box means match it.
struct DepthIntegral {
  int stride = 0;  // w + 1
  std::vector<double> sum;
  std::vector<uint32_t> count;

  DepthIntegral(const float* xyz, int w, int h)
      : stride(w + 1),
        sum(static_cast<size_t>(w + 1) * (h + 1), 0.0),
        count(static_cast<size_t>(w + 1) * (h + 1), 0) {
    for (int r = 0; r < h; ++r) {
      double* prev = &sum[static_cast<size_t>(r) * stride];
      double* cur = prev + stride;
      uint32_t* cprev = &count[static_cast<size_t>(r) * stride];
      uint32_t* ccur = cprev + stride;
      for (int c = 0; c < w; ++c) {
        cur[c + 1] = prev[c + 1] + cur[c] - prev[c];
        ccur[c + 1] = cprev[c + 1] + ccur[c] - cprev[c];
        const float z = xyz[3 * (static_cast<size_t>(r) * w + c) + 2];
        if (std::isfinite(z)) {
          cur[c + 1] += z;
          ++ccur[c + 1];
        }
      }
    }
  }
  // Mean depth of the box [x, x + bw) x [y, y + bh); false if it holds no depth.
  bool mean(int x, int y, int bw, int bh, float* out) const {
    const size_t ul = static_cast<size_t>(y) * stride + x, ur = ul + bw;
    const size_t ll = static_cast<size_t>(y + bh) * stride + x, lr = ll + bw;
    const uint32_t n = count[lr] + count[ul] - count[ur] - count[ll];
    if (n == 0) return false;
    *out = static_cast<float>((sum[lr] + sum[ul] - sum[ur] - sum[ll]) / n);
    return true;
  }
};

// Chamfer distance (1, 1.4) of each pixel to the nearest depth discontinuity or
// hole, two passes over the flat array as PCL does (its row-end reads included).
std::vector<float> distance_to_depth_change(const float* xyz, int w, int h, float factor) {
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<uint8_t> change(n, 0);
  auto z = [&](size_t i) { return xyz[3 * i + 2]; };
  for (int r = 0; r + 1 < h; ++r)
    for (int c = 0; c + 1 < w; ++c) {
      const size_t i = static_cast<size_t>(r) * w + c;
      const float d = z(i), dr = z(i + 1), dd = z(i + w);
      const float jump = factor * (std::abs(d) + 1.0f) * 2.0f;
      if (std::fabs(d - dr) > jump || !std::isfinite(d) || !std::isfinite(dr))
        change[i] = change[i + 1] = 1;
      if (std::fabs(d - dd) > jump || !std::isfinite(d) || !std::isfinite(dd))
        change[i] = change[i + w] = 1;
    }
  std::vector<float> dist(n);
  const float far = static_cast<float>(w + h);
  for (size_t i = 0; i < n; ++i) dist[i] = change[i] ? 0.0f : far;
  float* m = dist.data();
  for (int r = 1; r < h; ++r) {
    const float* prev = m + static_cast<size_t>(r - 1) * w;
    float* cur = m + static_cast<size_t>(r) * w;
    for (int c = 1; c < w; ++c) {
      const float v = std::min(std::min(prev[c - 1] + 1.4f, prev[c] + 1.0f),
                               std::min(cur[c - 1] + 1.0f, prev[c + 1] + 1.4f));
      if (v < cur[c]) cur[c] = v;
    }
  }
  for (int r = h - 2; r >= 0; --r) {
    const float* next = m + static_cast<size_t>(r + 1) * w;
    float* cur = m + static_cast<size_t>(r) * w;
    for (int c = w - 2; c >= 0; --c) {
      const float v = std::min(std::min(next[c - 1] + 1.4f, next[c] + 1.0f),
                               std::min(cur[c + 1] + 1.0f, next[c + 1] + 1.4f));
      if (v < cur[c]) cur[c] = v;
    }
  }
  return dist;
}

}  // namespace

std::vector<float> estimate_normals(const PlanningImage& img, const PlannerConfig& c,
                                    const std::vector<uint8_t>* skip, WorkSharing* sharing,
                                    int threads) {
  const int w = img.width, h = img.height;
  const float* xyz = img.xyz.data();
  std::vector<float> out(3 * static_cast<size_t>(w) * h, kNaN);
  const float smoothing_size = static_cast<float>(c.normal_smoothing_size);
  const int border = static_cast<int>(smoothing_size);
  if (w < 2 || h < 2 || 2 * border >= w || 2 * border >= h) return out;

  const std::vector<float> dist =
      distance_to_depth_change(xyz, w, h, static_cast<float>(c.normal_max_depth_change));
  const DepthIntegral depth(xyz, w, h);
  auto at = [&](size_t i) { return xyz + 3 * i; };

  auto rows = [&](int v0, int v1) {
    for (int v = v0; v < v1; ++v) {
      for (int u = border; u < w - border; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        const float z = at(i)[2];
        if (!std::isfinite(z) || (skip && (*skip)[i])) continue;
        // Depth-dependent smoothing, never across a depth change.
        const float smoothing = std::min(dist[i], smoothing_size + z / 10.0f);
        if (!(smoothing > 2.0f)) continue;
        const int s = static_cast<int>(smoothing), s2 = s / 2, s4 = s / 4;
        // Mean depths of the half-size boxes left, right, above and below.
        float zl, zr, zu, zd;
        if (!depth.mean(u - s2, v - s4, s2, s2, &zl) || !depth.mean(u + 1, v - s4, s2, s2, &zr) ||
            !depth.mean(u - s4, v - s2, s2, s2, &zu) || !depth.mean(u - s4, v + 1, s2, s2, &zd))
          continue;
        // The lateral steps between points a quarter window away (PCL takes the
        // vertical pair one pixel to the side; kept, so the normals are PCL's).
        const float* pl = at(i - s4 - 1);
        const float* pr = at(i + s4 + 1);
        const float* pu = at(i - static_cast<size_t>(s4) * w - 1);
        const float* pd = at(i + static_cast<size_t>(s4) * w + 1);
        const float dx_z = zr - zl, dy_z = zd - zu;
        const float dx_x = pr[0] - pl[0], dx_y = pr[1] - pl[1];
        const float dy_x = pd[0] - pu[0], dy_y = pd[1] - pu[1];
        float nx = dx_y * dy_z - dx_z * dy_y;
        float ny = dx_z * dy_x - dx_x * dy_z;
        float nz = dx_x * dy_y - dx_y * dy_x;
        const float len2 = nx * nx + ny * ny + nz * nz;
        if (len2 == 0.0f || !std::isfinite(len2)) continue;
        const float* p = at(i);
        if (nx * p[0] + ny * p[1] + nz * p[2] > 0) {  // point it back at the camera
          nx = -nx;
          ny = -ny;
          nz = -nz;
        }
        const float scale = 1.0f / std::sqrt(len2);
        nx *= scale;
        ny *= scale;
        nz *= scale;
        const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
        if (len < 1e-6f) continue;
        out[3 * i] = nx / len;
        out[3 * i + 1] = ny / len;
        out[3 * i + 2] = nz / len;
      }
    }
  };
  // Each pixel's normal depends on the image alone: bands of rows in any order.
  constexpr int kBands = 8;
  const int band = (h - 2 * border + kBands - 1) / kBands;
  auto job = [&](int b) { rows(border + b * band, std::min(h - border, border + (b + 1) * band)); };
  if (sharing) {
    sharing->parallel_for(kBands, threads, job);
  } else {
    for (int b = 0; b < kBands; ++b) job(b);
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
