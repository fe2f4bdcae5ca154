#ifndef CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_
#define CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_

#include <cstdint>
#include <random>
#include <vector>

#include "depth_camera.h"

namespace checkout::robot_sim {

/// A 2 MP webcam like the paper's Logitech QuickCam Pro 9000: 1600x1200, about 75 deg
/// diagonal field of view (f = 1300 px), optical blur and sensor noise.
struct ColorCameraModel {
  Pinhole k{1600, 1200, 1300, 1300, 799.5, 599.5};
  double blur_sigma_px = 0.7;
  double read_noise_dn = 1.5;   ///< sensor read noise, digital numbers
  double shot_gain = 0.04;      ///< variance per DN of signal (photon noise)
  bool noise = true;
};

/// RGB image, 3 bytes per pixel, rows packed.
struct ColorImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

/// Ray-cast colour camera: textured, lit (key light above the camera and a fill at
/// the lens), what is nearer occludes (fingers over the label), then blur and noise.
class ColorCamera {
 public:
  ColorCamera(const Eigen::Isometry3d& pose, const ColorCameraModel& model) : pose_(pose), model_(model) {}
  void render(const std::vector<Primitive>& prims, std::mt19937_64& rng, ColorImage* out) const;
  const Eigen::Isometry3d& pose() const { return pose_; }
  const ColorCameraModel& model() const { return model_; }

 private:
  Eigen::Isometry3d pose_;
  ColorCameraModel model_;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_
