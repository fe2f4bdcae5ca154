#ifndef CHECKOUT_ROBOT_SIM_DEPTH_CAMERA_H_
#define CHECKOUT_ROBOT_SIM_DEPTH_CAMERA_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "noise_rng.h"
#include "ray_caster.h"

namespace checkout::robot_sim {

/// Pinhole intrinsics, u = fx x / z + cx.
struct Pinhole {
  int width = 640, height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
};

/// Optical frame (x right, y down, z forward) of a camera at `eye` looking at `target`
/// with the image's "up" toward base +z.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Per-row culling of primitives by their projected bounding spheres, and each
/// primitive's intersection terms for rays from the camera's origin.
class ScreenCull {
 public:
  ScreenCull(const std::vector<Primitive>& prims, const Eigen::Isometry3d& cam, const Pinhole& k);
  /// Indices of primitives whose box covers row v; then test covers(i, u).
  const std::vector<int>& row(int v);
  bool covers(int i, double u) const { return u >= box_[i][0] && u <= box_[i][1]; }
  /// The columns covers(i, u) accepts: u_min(i) <= u <= u_max(i).
  double u_min(int i) const { return box_[i][0]; }
  double u_max(int i) const { return box_[i][1]; }
  const OriginTerms& terms(int i) const { return terms_[i]; }

 private:
  std::vector<std::array<double, 4>> box_;  // umin, umax, vmin, vmax
  std::vector<OriginTerms> terms_;
  std::vector<int> current_;
};

/// First hit among the culled primitives of `row` (indices) of `prims`, for the
/// ray from the camera's origin along `d`.
bool cast_culled(const std::vector<Primitive>& prims, const std::vector<int>& row,
                 const ScreenCull& cull, double u, const Eigen::Vector3d& d, Hit* hit);

/// Kinect v1 noise model (facts.md): axial (Nguyen et al. 2012), lateral, disparity
/// quantisation, projector shadows, grazing-angle and edge dropouts, range limits.
struct KinectNoise {
  bool enabled = true;
  double baseline_m = 0.075;
  double disparity_step_px = 1.0 / 8;
  double max_incidence_rad = 70.0 * 3.14159265358979 / 180;
  double min_range_m = 0.5, max_range_m = 4.0;
  double edge_dropout = 0.35;  ///< chance a pixel beside a depth jump has no depth
  /// sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 plus the grazing term (metres).
  static double axial_sigma(double z, double theta);
  /// sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) (pixels).
  static double lateral_sigma_px(double theta);
  /// Expected depth sigma of a fronto-parallel plane at z: axial noise combined with
  /// the uniform disparity quantisation error.
  double plane_sigma(double z, double fx) const;
};

/// One organized frame: xyz in the optical frame (NaN = no depth) and intensity.
struct DepthImage {
  Pinhole k;
  std::vector<float> xyz;          ///< width * height * 3
  std::vector<uint8_t> intensity;  ///< width * height
  std::vector<int16_t> item;       ///< ground-truth item index per pixel, -1 none
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
};

/// Ray-cast depth camera over Primitive solids.
class DepthCamera {
 public:
  DepthCamera(const Eigen::Isometry3d& pose, const Pinhole& k, const KinectNoise& noise)
      : pose_(pose), k_(k), noise_(noise) {}
  /// Renders one frame; `rng` drives every noise term (same seed, same frame).
  void render(const std::vector<Primitive>& prims, NoiseRng& rng, DepthImage* out) const;
  const Eigen::Isometry3d& pose() const { return pose_; }
  const Pinhole& intrinsics() const { return k_; }
  const KinectNoise& noise() const { return noise_; }

 private:
  Eigen::Isometry3d pose_;
  Pinhole k_;
  KinectNoise noise_;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_DEPTH_CAMERA_H_
