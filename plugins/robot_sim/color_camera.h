#ifndef CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_
#define CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_

#include <cstdint>
#include <random>
#include <vector>

#include "depth_camera.h"
#include "keyed_noise.h"

namespace checkout::robot_sim {

/// A 2 MP webcam like the paper's Logitech QuickCam Pro 9000: 1600x1200, about 75 deg
/// diagonal field of view (f = 1300 px), optical blur and sensor noise.
struct ColorCameraModel {
  Pinhole k{1600, 1200, 1300, 1300, 799.5, 599.5};
  double blur_sigma_px = 0.7;
  double read_noise_dn = 1.5;  ///< sensor read noise, digital numbers
  double shot_gain = 0.04;     ///< variance per DN of signal (photon noise)
  bool noise = true;
  /// Hand out only the part of the frame where something is (the held item, the
  /// hand), grown by `crop_margin_px` of background, like a camera read out over a
  /// region of interest. Off: the whole 1600x1200 frame.
  bool crop = false;
  int crop_margin_px = 32;
};

/// RGB image, 3 bytes per pixel, rows packed; a crop of the sensor frame when
/// x0/y0/width/height say so.
struct ColorImage {
  int width = 0, height = 0;
  int x0 = 0, y0 = 0;  ///< the top-left pixel's place in the full sensor frame
  std::vector<uint8_t> rgb;
};

/// Pixel rectangle [u0, u1) x [v0, v1); empty when u0 >= u1 or v0 >= v1.
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u0 >= u1 || v0 >= v1; }
};

/// The pixels of a `k` camera at `cam` (optical frame) that rays can hit any of
/// `prims` through: the union of the primitives' projected bounding boxes (clipped
/// at the near plane), grown by `grow_px`, clamped to the frame. Every pixel outside
/// sees nothing but the background.
PixelRect screen_rect(const std::vector<Primitive>& prims, const Eigen::Isometry3d& cam,
                      const Pinhole& k, int grow_px);

/// The unit ray directions of the pixels (u0 .. u0 + n - 1, v) of a `k` camera
/// with orientation `R` (optical frame in the world): exactly the numbers of
/// (R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1)).normalized(),
/// one component per array, a whole row in one loop that the compiler vectorises.
/// @pre n >= 0; dx, dy, dz hold n values each
void ray_directions(const Eigen::Matrix3d& R, const Pinhole& k, int v, int u0, int n, double* dx,
                    double* dy, double* dz);

/// Ray-cast colour camera: textured, lit (key light above the camera and a fill at
/// the lens), what is nearer occludes (fingers over the label), then blur and noise.
/// The noise is keyed per pixel (keyed_noise.h): frame `key` has the same pixels
/// whether rendered whole or cropped.
/// Rays are cast only inside screen_rect(); the rest of the frame is the background
/// wall, computed per row (the same pixels as casting them all).
class ColorCamera {
 public:
  ColorCamera(const Eigen::Isometry3d& pose, const ColorCameraModel& model)
      : pose_(pose), model_(model) {}
  void render(const std::vector<Primitive>& prims, const NoiseKey& key, ColorImage* out) const;
  const Eigen::Isometry3d& pose() const { return pose_; }
  const ColorCameraModel& model() const { return model_; }

 private:
  Eigen::Isometry3d pose_;
  ColorCameraModel model_;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_COLOR_CAMERA_H_
