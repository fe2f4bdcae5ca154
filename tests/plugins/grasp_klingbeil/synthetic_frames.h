// Depth frames rendered analytically (ray casting) for tests with known answers:
// a table plane with an optional box or upright cylinder on it.
#ifndef CHECKOUT_TESTS_PLUGINS_GRASP_KLINGBEIL_SYNTHETIC_FRAMES_H_
#define CHECKOUT_TESTS_PLUGINS_GRASP_KLINGBEIL_SYNTHETIC_FRAMES_H_

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "planner.h"
#include "planning_image.h"

namespace checkout::grasp_klingbeil::testing {

/// World: z up, table z = 0. Boxes stand on the table, turned by yaw_deg about
/// the vertical through their centre (0 = axis-aligned).
struct SceneBox {
  Eigen::Vector3d centre_xy_h;  ///< (x, y) of the centre, height
  Eigen::Vector2d size_xy;      ///< extent along its own x and y
  double yaw_deg = 0;
};
struct SceneCylinder {
  Eigen::Vector2d axis_xy;
  double radius, height;
};

/// The rendered frame; pixel labels 0 = table, 1 = object, 2 = wall, -1 = nothing.
struct SyntheticFrame {
  int width = 0, height = 0;
  std::vector<float> xyz;
  std::vector<int> label;
  Intrinsics intrinsics;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  DepthFrameView view() const {
    return {width, height, xyz.data(), intrinsics, Eigen::Isometry3d::Identity()};
  }
  int label_at(double u, double v) const;
};

/// Depth noise after robot_sim's Kinect model (plugins/robot_sim/depth_camera.cc,
/// KinectNoise), reduced to what moves silhouettes: each ray cast through its
/// pixel jittered by `lateral_px` (Gaussian, both axes) and its point put on
/// the pixel's own ray at that depth; depth noise 0.0012 + 0.0019 (z - 0.4)^2 m
/// (1 sigma); disparity rounded to `disparity_step_px` with the given baseline;
/// a pixel beside a depth jump of more than max(15 mm, 3 % z) dropped with
/// `edge_dropout`. Same seed, same frame.
struct SensorNoise {
  unsigned seed = 1;
  double lateral_px = 0.8;
  double disparity_step_px = 1.0 / 8;
  double baseline_m = 0.075;
  double edge_dropout = 0.35;
};

/// A 640x480 Kinect camera (f = 525) at `height` above the world origin, looking
/// down and tilted by `tilt_deg` about world x (0 = straight down). With
/// `wall_y`, a vertical wall stands on the table at world y = wall_y (the camera
/// sits at negative y and looks toward it). With `noise`, measured as that
/// says (else exactly).
SyntheticFrame render(double height, double tilt_deg, const std::optional<SceneBox>& box,
                      const std::optional<SceneCylinder>& cylinder,
                      const std::optional<double>& wall_y = std::nullopt,
                      const std::optional<SensorNoise>& noise = std::nullopt);

/// An n x n px planning image from a camera looking straight down (focal length
/// `f` px, centre (n - 1) / 2): each pixel measured at the depth `depth` gives for
/// its ray (x / z, y / z); no table plane set.
PlanningImage downward_planning_image(int n, double f,
                                      const std::function<float(const Eigen::Vector2d&)>& depth);

/// A 60 x 60 px planning image of a table 1 m below a downward camera, 1 cm per
/// pixel (f = 100, centre 29.5): every pixel measured, at z = 1 in the camera
/// frame; no table plane set.
PlanningImage flat_planning_image();

}  // namespace checkout::grasp_klingbeil::testing

#endif  // CHECKOUT_TESTS_PLUGINS_GRASP_KLINGBEIL_SYNTHETIC_FRAMES_H_
