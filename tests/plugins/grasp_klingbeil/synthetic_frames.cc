#include "synthetic_frames.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace checkout::grasp_klingbeil::testing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double hit_box(const Eigen::Vector3d& o_world, const Eigen::Vector3d& d_world, const SceneBox& b) {
  // The ray in the box's own frame (origin below its centre on the table).
  const Eigen::Vector3d centre(b.centre_xy_h.x(), b.centre_xy_h.y(), 0);
  const Eigen::Matrix3d to_box =
      Eigen::AngleAxisd(-b.yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  const Eigen::Vector3d o = to_box * (o_world - centre), d = to_box * d_world;
  const Eigen::Vector3d lo(-b.size_xy.x() / 2, -b.size_xy.y() / 2, 0);
  const Eigen::Vector3d hi(b.size_xy.x() / 2, b.size_xy.y() / 2, b.centre_xy_h.z());
  double t0 = 0, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return kInf;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0;
}

double hit_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SceneCylinder& c) {
  double best = kInf;
  const double ox = o.x() - c.axis_xy.x(), oy = o.y() - c.axis_xy.y();
  const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (ox * d.x() + oy * d.y()),
               cc = ox * ox + oy * oy - c.radius * c.radius;
  const double disc = b * b - 4 * a * cc;
  if (a > 1e-12 && disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    const double z = o.z() + t * d.z();
    if (t > 0 && z >= 0 && z <= c.height) best = t;
  }
  if (std::abs(d.z()) > 1e-12) {  // the top cap
    const double t = (c.height - o.z()) / d.z();
    const double x = ox + t * d.x(), y = oy + t * d.y();
    if (t > 0 && x * x + y * y <= c.radius * c.radius) best = std::min(best, t);
  }
  return best;
}

}  // namespace

int SyntheticFrame::label_at(double u, double v) const {
  const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
  if (iu < 0 || iv < 0 || iu >= width || iv >= height) return -1;
  return label[static_cast<size_t>(iv) * width + iu];
}

SyntheticFrame render(double height, double tilt_deg, const std::optional<SceneBox>& box,
                      const std::optional<SceneCylinder>& cylinder,
                      const std::optional<double>& wall_y,
                      const std::optional<SensorNoise>& noise) {
  SyntheticFrame f;
  f.width = 640;
  f.height = 480;
  f.intrinsics = {525, 525, 319.5, 239.5};
  // Camera axes in the world: straight down has x = world x, y = -world y, z = -world z.
  Eigen::Matrix3d down;
  down.col(0) = Eigen::Vector3d::UnitX();
  down.col(1) = -Eigen::Vector3d::UnitY();
  down.col(2) = -Eigen::Vector3d::UnitZ();
  const double tilt = tilt_deg * std::numbers::pi / 180.0;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix() * down;
  // Keep the world origin at the image centre.
  const Eigen::Vector3d C = -R.col(2) * (height / std::cos(tilt));
  f.world_from_camera.linear() = R;
  f.world_from_camera.translation() = C;
  const size_t n = static_cast<size_t>(f.width) * f.height;
  f.xyz.assign(3 * n, std::numeric_limits<float>::quiet_NaN());
  f.label.assign(n, -1);
  std::mt19937 rng(noise ? noise->seed : 1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const Eigen::Vector3d dc((u - f.intrinsics.cx) / f.intrinsics.fx,
                               (v - f.intrinsics.cy) / f.intrinsics.fy, 1);
      Eigen::Vector3d dj = dc;  // the ray cast: jittered with noise
      if (noise) {
        const double du = noise->lateral_px * gauss(rng), dv = noise->lateral_px * gauss(rng);
        dj = Eigen::Vector3d((u + du - f.intrinsics.cx) / f.intrinsics.fx,
                             (v + dv - f.intrinsics.cy) / f.intrinsics.fy, 1);
      }
      const Eigen::Vector3d dw = R * dj;
      double t = dw.z() < -1e-9 ? -C.z() / dw.z() : kInf;
      int label = t < kInf ? 0 : -1;
      if (box) {
        const double tb = hit_box(C, dw, *box);
        if (tb < t) {
          t = tb;
          label = 1;
        }
      }
      if (cylinder) {
        const double tc = hit_cylinder(C, dw, *cylinder);
        if (tc < t) {
          t = tc;
          label = 1;
        }
      }
      if (wall_y && dw.y() > 1e-9) {
        const double tw = (*wall_y - C.y()) / dw.y();
        if (tw > 0 && tw < t && C.z() + tw * dw.z() <= 2.0) {
          t = tw;
          label = 2;
        }
      }
      if (!(t < kInf) || t > 4.0) continue;
      const size_t i = static_cast<size_t>(v) * f.width + u;
      double z = t;  // dj.z() = 1: the depth
      if (noise) {
        z += (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4)) * gauss(rng);
        const double fb = f.intrinsics.fx * noise->baseline_m;
        const double d = std::round(fb / z / noise->disparity_step_px) * noise->disparity_step_px;
        if (d <= 0) continue;
        z = fb / d;
      }
      for (int a = 0; a < 3; ++a) f.xyz[3 * i + a] = static_cast<float>(z * dc[a]);
      f.label[i] = label;
    }
  }
  if (noise && noise->edge_dropout > 0) {
    // Ragged edges: the correlation window fails beside depth jumps.
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const std::vector<float> xyz = f.xyz;
    const int w = f.width;
    for (int v = 1; v + 1 < f.height; ++v)
      for (int u = 1; u + 1 < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        const float z = xyz[3 * i + 2];
        if (std::isnan(z)) continue;
        bool edge = false;
        for (size_t j : {i - 1, i + 1, i - w, i + w}) {
          const float zj = xyz[3 * j + 2];
          if (std::isnan(zj) || std::abs(zj - z) > std::max(0.015f, 0.03f * z)) edge = true;
        }
        if (edge && uni(rng) < noise->edge_dropout)
          for (int a = 0; a < 3; ++a) f.xyz[3 * i + a] = std::numeric_limits<float>::quiet_NaN();
      }
  }
  return f;
}

PlanningImage downward_planning_image(int n, double f,
                                      const std::function<float(const Eigen::Vector2d&)>& depth) {
  PlanningImage img;
  img.width = img.height = n;
  const double c = (n - 1) / 2.0;
  img.intrinsics = {f, f, c, c};
  img.xyz.assign(3 * static_cast<size_t>(n) * n, 0.f);
  img.source.assign(static_cast<size_t>(n) * n, 0);
  for (int v = 0; v < n; ++v)
    for (int u = 0; u < n; ++u) {
      const Eigen::Vector2d ray((u - c) / f, (v - c) / f);
      const float z = depth(ray);
      float* p = &img.xyz[3 * (static_cast<size_t>(v) * n + u)];
      p[0] = static_cast<float>(ray.x() * z);
      p[1] = static_cast<float>(ray.y() * z);
      p[2] = z;
    }
  return img;
}

PlanningImage flat_planning_image() {
  return downward_planning_image(60, 100, [](const Eigen::Vector2d&) { return 1.f; });
}

}  // namespace checkout::grasp_klingbeil::testing
