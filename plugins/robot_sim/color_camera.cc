#include "color_camera.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace checkout::robot_sim {

void ColorCamera::render(const std::vector<Primitive>& prims, std::mt19937_64& rng,
                         ColorImage* out) const {
  const Pinhole& k = model_.k;
  cv::Mat img(k.height, k.width, CV_32FC3);
  const Eigen::Matrix3d& R = pose_.linear();
  const Eigen::Vector3d o = pose_.translation();
  const Eigen::Vector3d key = (R * Eigen::Vector3d(0.3, -1.0, -1.0)).normalized();  // towards the light
  const Eigen::Vector3d fill = -R.col(2);
  ScreenCull cull(prims, pose_, k);
  for (int v = 0; v < k.height; ++v) {
    const std::vector<int> row = cull.row(v);
    auto* px = img.ptr<cv::Vec3f>(v);
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = (R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)).normalized();
      Hit hit;
      Eigen::Vector3d c;
      if (!cast_culled(prims, row, cull, u, o, d, &hit)) {
        // A dim wall behind the cell, lighter toward the top.
        c = Eigen::Vector3d::Constant(0.30 + 0.10 * (1.0 - double(v) / k.height));
      } else {
        const Primitive& p = prims[hit.prim];
        const double cos_view = std::max(std::abs(hit.normal.dot(d)), 0.05);
        const Eigen::Vector3d refl = reflectance(p, hit, hit.t / k.fx / cos_view);
        const double shade = 0.25 + 0.55 * std::max(0.0, hit.normal.dot(key)) + 0.35 * std::max(0.0, hit.normal.dot(fill));
        c = refl * shade;
      }
      px[u] = cv::Vec3f(static_cast<float>(c.x() * 255), static_cast<float>(c.y() * 255), static_cast<float>(c.z() * 255));
    }
  }
  if (model_.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), model_.blur_sigma_px);
  out->width = k.width;
  out->height = k.height;
  out->rgb.resize(static_cast<size_t>(k.width) * k.height * 3);
  std::normal_distribution<float> gauss(0.f, 1.f);
  uint8_t* dst = out->rgb.data();
  for (int v = 0; v < k.height; ++v) {
    const float* src = img.ptr<float>(v);
    for (int i = 0; i < k.width * 3; ++i) {
      float val = src[i];
      if (model_.noise) {
        const float sigma = std::sqrt(static_cast<float>(model_.read_noise_dn * model_.read_noise_dn) +
                                      static_cast<float>(model_.shot_gain) * std::max(val, 0.f));
        val += sigma * gauss(rng);
      }
      *dst++ = static_cast<uint8_t>(std::clamp(val + 0.5f, 0.f, 255.f));
    }
  }
}

}  // namespace checkout::robot_sim
