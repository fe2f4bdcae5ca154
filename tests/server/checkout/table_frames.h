// Synthetic depth frames of a table for the perception tests (table_check,
// grasp_faces, push_plan).
#ifndef CHECKOUT_TESTS_SERVER_CHECKOUT_TABLE_FRAMES_H_
#define CHECKOUT_TESTS_SERVER_CHECKOUT_TABLE_FRAMES_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "checkout/plugin.h"

namespace checkout::runner::testing {

// A synthetic frame of a camera 1 m above (0.6, 0, 0) looking straight down:
// optical x = -y, y = -x, z = -z of the base frame. `height(x, y)` is the scene;
// 2 mm per pixel at the table.
struct TableFrame {
  template <class Height>
  TableFrame(Height height, double noise_m, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0, noise_m);
    xyz.resize(kW * kH * 3);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        // Pixel ray through (u, v) at the table: 2 mm per pixel at 1 m.
        const double xc = (u - kW / 2) * 0.002, yc = (v - kH / 2) * 0.002;
        const double bx = 0.6 - yc, by = -xc;
        const double z = 1.0 - height(bx, by) + (noise_m > 0 ? n(rng) : 0);
        float* p = &xyz[(v * kW + u) * 3];
        p[0] = static_cast<float>(xc * z);
        p[1] = static_cast<float>(yc * z);
        p[2] = static_cast<float>(z);
      }
    f.width = kW;
    f.height = kH;
    f.xyz = xyz.data();
    f.intrinsics = {500, 500, kW / 2.0, kH / 2.0};
    f.camera_pose.position[0] = 0.6;
    f.camera_pose.position[2] = 1.0;
    f.camera_pose.orientation[1] = std::sqrt(0.5);
    f.camera_pose.orientation[2] = -std::sqrt(0.5);
  }
  static constexpr int kW = 160, kH = 120;
  std::vector<float> xyz;
  checkout_depth_frame f{};
};

/// The pixel (u, v) that sees the base-frame table point (x, y).
inline void pixel_of(double x, double y, double* u, double* v) {
  *u = -y / 0.002 + TableFrame::kW / 2;
  *v = (0.6 - x) / 0.002 + TableFrame::kH / 2;
}

}  // namespace checkout::runner::testing

#endif  // CHECKOUT_TESTS_SERVER_CHECKOUT_TABLE_FRAMES_H_
