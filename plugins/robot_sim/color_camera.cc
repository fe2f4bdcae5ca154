#include "color_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace checkout::robot_sim {
namespace {

// Bounding-box half extents in the primitive's frame (MuJoCo: a cylinder's and a
// capsule's axis is local z; half = (radius, half-length, 0)).
Eigen::Vector3d box_half(const Primitive& p) {
  switch (p.type) {
    case Shape::kBox:
      return p.half;
    case Shape::kCylinder:
      return {p.half.x(), p.half.x(), p.half.y()};
    default:
      return {p.half.x(), p.half.x(), p.half.y() + p.half.x()};
  }
}

// The background wall's colour in row v, as render() has always computed it.
cv::Vec3f wall(int v, int height) {
  const double c = 0.30 + 0.10 * (1.0 - double(v) / height);
  const float f = static_cast<float>(c * 255);
  return {f, f, f};
}

}  // namespace

PixelRect screen_rect(const std::vector<Primitive>& prims, const Eigen::Isometry3d& cam,
                      const Pinhole& k, int grow_px) {
  // Rays leave the lens with z > 0; clip the boxes just in front of it so that a
  // box reaching behind the camera still covers what it covers in front.
  constexpr double kNear = 1e-4;
  const Eigen::Isometry3d inv = cam.inverse();
  auto clampi = [](double x, int lo, int hi) {
    return static_cast<int>(std::clamp(x, static_cast<double>(lo), static_cast<double>(hi)));
  };
  PixelRect all;
  for (const Primitive& p : prims) {
    // Each box's projection on its own, cut to the frame: a box wholly outside it
    // (the table below the frame, say) adds nothing.
    double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
    auto add = [&](const Eigen::Vector3d& c) {
      const double u = k.cx + k.fx * c.x() / c.z(), v = k.cy + k.fy * c.y() / c.z();
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    };
    const Eigen::Vector3d e = box_half(p);
    Eigen::Vector3d c[8];
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d s((i & 1) ? e.x() : -e.x(), (i & 2) ? e.y() : -e.y(),
                              (i & 4) ? e.z() : -e.z());
      c[i] = inv * (p.pos + p.rot * s);
      if (c[i].z() >= kNear) add(c[i]);
    }
    for (int i = 0; i < 8; ++i)
      for (int bit = 1; bit < 8; bit <<= 1) {
        const int j = i | bit;
        if (j == i || (c[i].z() >= kNear) == (c[j].z() >= kNear)) continue;
        const double t = (kNear - c[i].z()) / (c[j].z() - c[i].z());
        Eigen::Vector3d x = c[i] + t * (c[j] - c[i]);
        x.z() = kNear;
        add(x);
      }
    if (!(u1 >= u0) || !(v1 >= v0)) continue;
    PixelRect r;
    r.u0 = clampi(std::floor(u0) - grow_px, 0, k.width);
    r.u1 = clampi(std::ceil(u1) + 1 + grow_px, 0, k.width);
    r.v0 = clampi(std::floor(v0) - grow_px, 0, k.height);
    r.v1 = clampi(std::ceil(v1) + 1 + grow_px, 0, k.height);
    if (r.empty()) continue;
    all = all.empty() ? r
                      : PixelRect{std::min(all.u0, r.u0), std::min(all.v0, r.v0),
                                  std::max(all.u1, r.u1), std::max(all.v1, r.v1)};
  }
  return all;
}

void ColorCamera::render(const std::vector<Primitive>& prims, const NoiseKey& noise_key,
                         ColorImage* out) const {
  const Pinhole& k = model_.k;
  // Reused between frames: a fresh 23 MB float frame per view was a third of the
  // renderer's time in page faults and clearing.
  thread_local cv::Mat img, blurred;
  img.create(k.height, k.width, CV_32FC3);
  const Eigen::Matrix3d& R = pose_.linear();
  const Eigen::Vector3d key =
      (R * Eigen::Vector3d(0.3, -1.0, -1.0)).normalized();  // towards the light
  const Eigen::Vector3d fill = -R.col(2);
  // The blur reaches 3 px (sigma 0.7); 1 px more against rounding at the boxes' edges.
  const PixelRect cast = screen_rect(prims, pose_, k, 1);
  PixelRect frame{0, 0, k.width, k.height};
  if (model_.crop) {
    const int m = std::max(model_.crop_margin_px, 4);
    frame = cast.empty()
                ? PixelRect{k.width / 2 - m, k.height / 2 - m, k.width / 2 + m, k.height / 2 + m}
                : PixelRect{std::max(cast.u0 - m, 0), std::max(cast.v0 - m, 0),
                            std::min(cast.u1 + m, k.width), std::min(cast.v1 + m, k.height)};
  }
  // What the blur of `frame` reads: 8 px around it.
  const PixelRect need{std::max(frame.u0 - 8, 0), std::max(frame.v0 - 8, 0),
                       std::min(frame.u1 + 8, k.width), std::min(frame.v1 + 8, k.height)};
  ScreenCull cull(prims, pose_, k);
  for (int v = need.v0; v < need.v1; ++v) {
    auto* px = img.ptr<cv::Vec3f>(v);
    const cv::Vec3f bg = wall(v, k.height);
    const bool row_cast = v >= cast.v0 && v < cast.v1;
    const int c0 = row_cast ? std::max(cast.u0, need.u0) : need.u1,
              c1 = row_cast ? std::min(cast.u1, need.u1) : need.u1;
    for (int u = need.u0; u < std::min(c0, need.u1); ++u) px[u] = bg;
    for (int u = std::max(c1, need.u0); u < need.u1; ++u) px[u] = bg;
    if (c0 >= c1) continue;
    const std::vector<int> row = cull.row(v);
    for (int u = c0; u < c1; ++u) {
      const Eigen::Vector3d d =
          (R * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0)).normalized();
      Hit hit;
      if (!cast_culled(prims, row, cull, u, d, &hit)) {
        px[u] = bg;
        continue;
      }
      const Primitive& p = prims[hit.prim];
      const double cos_view = std::max(std::abs(hit.normal.dot(d)), 0.05);
      const Eigen::Vector3d refl = reflectance(p, hit, hit.t / k.fx / cos_view);
      const double shade = 0.25 + 0.55 * std::max(0.0, hit.normal.dot(key)) +
                           0.35 * std::max(0.0, hit.normal.dot(fill));
      const Eigen::Vector3d c = refl * shade;
      px[u] = cv::Vec3f(static_cast<float>(c.x() * 255), static_cast<float>(c.y() * 255),
                        static_cast<float>(c.z() * 255));
    }
  }
  const cv::Rect roi(frame.u0, frame.v0, frame.u1 - frame.u0, frame.v1 - frame.v0);
  // A sub-matrix's blur reads its parent's pixels beyond its edge (no
  // BORDER_ISOLATED), so the crop is the same pixels as the whole frame's blur.
  const cv::Mat& src = img(roi);
  if (model_.blur_sigma_px > 0)
    cv::GaussianBlur(src, blurred, cv::Size(0, 0), model_.blur_sigma_px);
  const cv::Mat& shown = model_.blur_sigma_px > 0 ? blurred : src;
  out->width = roi.width;
  out->height = roi.height;
  out->x0 = roi.x;
  out->y0 = roi.y;
  out->rgb.resize(static_cast<size_t>(roi.width) * roi.height * 3);
  // Read and shot noise, keyed by the pixel's place in the whole sensor frame.
  const KeyedNormals normals(noise_key);
  const float read_var = static_cast<float>(model_.read_noise_dn * model_.read_noise_dn);
  const float gain = static_cast<float>(model_.shot_gain);
  uint8_t* dst = out->rgb.data();
  for (int v = 0; v < roi.height; ++v) {
    const float* row = shown.ptr<float>(v);
    const uint64_t first = static_cast<uint64_t>(roi.y + v) * k.width + roi.x;
    for (int u = 0; u < roi.width; ++u) {
      float g[3] = {0, 0, 0};
      if (model_.noise) normals.pixel(first + u, g);
      for (int c = 0; c < 3; ++c) {
        float val = row[3 * u + c];
        if (model_.noise) val += std::sqrt(read_var + gain * std::max(val, 0.f)) * g[c];
        dst[3 * u + c] = static_cast<uint8_t>(std::clamp(val + 0.5f, 0.f, 255.f));
      }
    }
    dst += roi.width * 3;
  }
}

}  // namespace checkout::robot_sim
