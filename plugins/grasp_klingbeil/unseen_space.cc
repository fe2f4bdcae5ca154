#include "unseen_space.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>

namespace checkout::grasp_klingbeil {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

std::vector<float> unseen_space(const PlanningImage& img, const Eigen::Vector3d& C, double margin) {
  const int w = img.width, h = img.height;
  const Intrinsics& k = img.intrinsics;
  const size_t n = static_cast<size_t>(w) * h;
  // The real camera's projection, homogeneous: the image line from pixel p
  // toward the camera runs along E.xy - p E.z (also when E.z <= 0, i.e. the
  // camera is level with or above this view's optical centre).
  const Eigen::Vector3d E(k.fx * C.x() + k.cx * C.z(), k.fy * C.y() + k.cy * C.z(), C.z());
  auto toward = [&](double u, double v) {
    return Eigen::Vector2d(E.x() - u * E.z(), E.y() - v * E.z());
  };
  // Sweep along the image axis the lines mostly follow: each line (row or
  // column) after its neighbour toward the camera, so a pixel's predecessor on
  // its line toward the camera is done first.
  const Eigen::Vector2d mid = toward(0.5 * (w - 1), 0.5 * (h - 1));
  const bool rows = std::abs(mid.y()) >= std::abs(mid.x());
  const int lines = rows ? h : w, along = rows ? w : h;
  auto line_step = [&](int line) {  // toward the camera, per line; 0 = none
    const Eigen::Vector2d d = rows ? toward(0.5 * (w - 1), line) : toward(line, 0.5 * (h - 1));
    const double s = rows ? d.y() : d.x();
    return s > 1e-9 ? 1 : (s < -1e-9 ? -1 : 0);
  };
  std::vector<float> top(3 * n, kNaN);
  auto process = [&](int line, bool pred_done) {
    const int step = line_step(line);
    for (int a = 0; a < along; ++a) {
      const int u = rows ? a : line, v = rows ? line : a;
      const size_t i = static_cast<size_t>(v) * w + u;
      float* out = &top[3 * i];
      if (img.source[i] >= 0 && img.valid(static_cast<int>(i))) {
        for (int c = 0; c < 3; ++c) out[c] = img.xyz[3 * i + c];
        continue;
      }
      const Eigen::Vector3d r((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      // Where the unseen column ends: the pixel's own (filled) point, else the table.
      double floor_z = std::numeric_limits<double>::infinity();
      if (img.valid(static_cast<int>(i))) {
        floor_z = img.z(static_cast<int>(i));
      } else if (img.has_plane()) {
        const double nr = img.plane_n[0] * r.x() + img.plane_n[1] * r.y() + img.plane_n[2] * r.z();
        if (std::abs(nr) > 1e-9 && -img.plane_d / nr > 0) floor_z = -img.plane_d / nr;
      }
      double z = floor_z;
      if (pred_done && step != 0) {
        const Eigen::Vector2d d = toward(u, v);
        const double lead = rows ? std::abs(d.y()) : std::abs(d.x());
        const double off = (rows ? d.x() : d.y()) / lead;  // across, per line
        const int pa = static_cast<int>(std::lround(a + off));
        if (pa >= 0 && pa < along) {
          const int pu = rows ? pa : line + step, pv = rows ? line + step : pa;
          const float* p = &top[3 * (static_cast<size_t>(pv) * w + pu)];
          if (!std::isnan(p[2])) {
            // The camera's ray through the predecessor's top, continued to this
            // pixel's ray (both lie in one plane with the view's centre).
            const Eigen::Vector3d W = Eigen::Vector3d(p[0], p[1], p[2]) - C;
            const Eigen::Vector3d cross = r.cross(W);
            const double aa = cross.squaredNorm();
            if (aa > 1e-18) {
              const double t = cross.dot(C.cross(W)) / aa;
              const Eigen::Vector3d X = t * r;
              if (t > 0 && (X - C).dot(W) >= W.squaredNorm() * (1 - 1e-9) && t < z) z = t;
            }
          }
        }
      }
      if (std::isfinite(z))
        for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(z * r[c]);
    }
  };
  // Lines in dependency order; a cycle (two middle lines facing each other when
  // the camera projects inside the image) is cut: its first line has no predecessor.
  std::vector<uint8_t> state(lines, 0);  // 0 todo, 1 queued, 2 done
  std::vector<int> chain;
  for (int l = 0; l < lines; ++l) {
    chain.clear();
    for (int x = l; x >= 0 && x < lines && state[x] == 0;) {
      state[x] = 1;
      chain.push_back(x);
      const int s = line_step(x);
      if (s == 0) break;
      x += s;
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int pred = *it + line_step(*it);
      process(*it, line_step(*it) != 0 && pred >= 0 && pred < lines && state[pred] == 2);
      state[*it] = 2;
    }
  }
  std::vector<float> out = img.xyz;
  for (size_t i = 0; i < n; ++i) {
    if (img.source[i] >= 0 && img.valid(static_cast<int>(i))) continue;
    const float tz = top[3 * i + 2];
    if (std::isnan(tz)) continue;
    if (img.valid(static_cast<int>(i)) && !(tz < img.z(static_cast<int>(i)) - margin)) continue;
    for (int c = 0; c < 3; ++c) out[3 * i + c] = top[3 * i + c];
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
