#include "depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace checkout::robot_sim {

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);  // looking straight down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

ScreenCull::ScreenCull(const std::vector<Primitive>& prims, const Eigen::Isometry3d& cam,
                       const Pinhole& k) {
  const Eigen::Isometry3d inv = cam.inverse();
  constexpr double kAll = 1e9;
  for (const Primitive& p : prims) {
    terms_.push_back(origin_terms(p, cam.translation()));
    const Eigen::Vector3d c = inv * p.pos;
    const double r = p.bound;
    if (c.z() - r < 0.01) {
      box_.push_back({-kAll, kAll, -kAll, kAll});
      continue;
    }
    // x/z over the sphere's bounding box is extreme at its corners.
    const double zn = c.z() - r, zf = c.z() + r;
    const double u0 = k.cx + k.fx * std::min((c.x() - r) / zn, (c.x() - r) / zf);
    const double u1 = k.cx + k.fx * std::max((c.x() + r) / zn, (c.x() + r) / zf);
    const double v0 = k.cy + k.fy * std::min((c.y() - r) / zn, (c.y() - r) / zf);
    const double v1 = k.cy + k.fy * std::max((c.y() + r) / zn, (c.y() + r) / zf);
    box_.push_back({u0 - 2, u1 + 2, v0 - 2, v1 + 2});
  }
}

const std::vector<int>& ScreenCull::row(int v) {
  current_.clear();
  for (size_t i = 0; i < box_.size(); ++i)
    if (v >= box_[i][2] && v <= box_[i][3]) current_.push_back(static_cast<int>(i));
  return current_;
}

bool cast_culled(const std::vector<Primitive>& prims, const std::vector<int>& row,
                 const ScreenCull& cull, double u, const Eigen::Vector3d& d, Hit* hit) {
  bool any = false;
  double t_max = std::numeric_limits<double>::infinity();
  Hit h;
  for (int i : row) {
    if (!cull.covers(i, u)) continue;
    if (intersect(prims[i], cull.terms(i), d, t_max, &h)) {
      t_max = h.t;
      *hit = h;
      hit->prim = i;
      any = true;
    }
  }
  return any;
}

double KinectNoise::axial_sigma(double z, double theta) {
  const double half_pi = 1.5707963267948966;
  const double g = theta / std::max(half_pi - theta, 1e-3);
  return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4) + 0.0001 / std::sqrt(z) * g * g;
}

double KinectNoise::lateral_sigma_px(double theta) {
  const double half_pi = 1.5707963267948966;
  return 0.8 + 0.035 * theta / std::max(half_pi - theta, 1e-3);
}

double KinectNoise::plane_sigma(double z, double fx) const {
  const double axial = axial_sigma(z, 0);
  const double step = z * z / (fx * baseline_m) * disparity_step_px;
  return std::sqrt(axial * axial + step * step / 12);
}

void DepthCamera::render(const std::vector<Primitive>& prims, NoiseRng& rng,
                         DepthImage* out) const {
  const int w = k_.width, h = k_.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out->k = k_;
  out->camera_pose = pose_;
  out->xyz.assign(static_cast<size_t>(w) * h * 3, nan);
  out->intensity.assign(static_cast<size_t>(w) * h, 0);
  out->item.assign(static_cast<size_t>(w) * h, -1);
  std::vector<float> z(static_cast<size_t>(w) * h, nan), theta(static_cast<size_t>(w) * h, 0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::Matrix3d& R = pose_.linear();
  ScreenCull cull(prims, pose_, k_);
  // The camera's light sits at the lens, like the Kinect's IR projector.
  for (int v = 0; v < h; ++v) {
    const std::vector<int> row = cull.row(v);
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      double du = 0, dv = 0;
      if (noise_.enabled) {
        du = 0.8 * gauss(rng);
        dv = 0.8 * gauss(rng);
      }
      Eigen::Vector3d dc((u + du - k_.cx) / k_.fx, (v + dv - k_.cy) / k_.fy, 1.0);
      dc.normalize();
      Hit hit;
      if (!cast_culled(prims, row, cull, u + du, R * dc, &hit)) continue;
      double th = std::acos(std::clamp(-hit.normal.dot(R * dc), -1.0, 1.0));
      if (noise_.enabled && th > 0.6) {
        // Lateral noise grows toward grazing incidence: re-cast with the full sigma.
        const double s = KinectNoise::lateral_sigma_px(std::min(th, 1.5));
        dc = Eigen::Vector3d((u + s * gauss(rng) - k_.cx) / k_.fx,
                             (v + s * gauss(rng) - k_.cy) / k_.fy, 1.0)
                 .normalized();
        Hit h2;
        if (!cast_culled(prims, row, cull, u, R * dc, &h2)) continue;
        hit = h2;
        th = std::acos(std::clamp(-hit.normal.dot(R * dc), -1.0, 1.0));
      }
      const Primitive& p = prims[hit.prim];
      z[i] = static_cast<float>(hit.t * dc.z());
      theta[i] = static_cast<float>(th);
      out->item[i] = static_cast<int16_t>(p.item);
      const Eigen::Vector3d refl = reflectance(p, hit, hit.t / k_.fx);
      const double lum = 0.3 * refl.x() + 0.59 * refl.y() + 0.11 * refl.z();
      out->intensity[i] =
          static_cast<uint8_t>(std::clamp(255.0 * lum * (0.25 + 0.75 * std::cos(th)), 0.0, 255.0));
    }
  }
  if (noise_.enabled) {
    const double fb = k_.fx * noise_.baseline_m;
    // Projector shadows: the projector sits baseline_m to the camera's right (+x), so
    // a surface point is dark when a nearer point on the same row maps to a smaller
    // projector column (z-buffer along the epipolar line).
    for (int v = 0; v < h; ++v) {
      double run_min = std::numeric_limits<double>::infinity();
      for (int u = w - 1; u >= 0; --u) {
        float& zz = z[static_cast<size_t>(v) * w + u];
        if (std::isnan(zz)) continue;
        const double up = u - fb / zz;
        if (up > run_min + 0.5)
          zz = nan;
        else
          run_min = std::min(run_min, up);
      }
    }
    // Ragged edges: the correlation window fails beside disparity jumps.
    std::vector<float> z0 = z;
    for (int v = 1; v + 1 < h; ++v) {
      for (int u = 1; u + 1 < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        if (std::isnan(z0[i])) continue;
        bool edge = false;
        for (size_t j : {i - 1, i + 1, i - w, i + w}) {
          const float zj = z0[j];
          if (std::isnan(zj) || std::abs(zj - z0[i]) > std::max(0.015, 0.03 * z0[i])) edge = true;
        }
        if (edge && uni(rng) < noise_.edge_dropout) z[i] = nan;
      }
    }
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      double zz = z[i];
      if (std::isnan(zz)) continue;
      if (noise_.enabled) {
        if (theta[i] > noise_.max_incidence_rad || zz < noise_.min_range_m ||
            zz > noise_.max_range_m)
          continue;
        zz += KinectNoise::axial_sigma(zz, theta[i]) * gauss(rng);
        const double fb = k_.fx * noise_.baseline_m;
        const double d = std::round(fb / zz / noise_.disparity_step_px) * noise_.disparity_step_px;
        if (d <= 0) continue;
        zz = fb / d;
      }
      out->xyz[3 * i + 0] = static_cast<float>((u - k_.cx) / k_.fx * zz);
      out->xyz[3 * i + 1] = static_cast<float>((v - k_.cy) / k_.fy * zz);
      out->xyz[3 * i + 2] = static_cast<float>(zz);
    }
  }
}

}  // namespace checkout::robot_sim
