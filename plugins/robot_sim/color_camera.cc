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

PixelRect screen_rect(const Primitive& p, const Eigen::Isometry3d& inv, const Pinhole& k,
                      int grow_px) {
  // Rays leave the lens with z > 0; clip the box just in front of it so that a
  // box reaching behind the camera still covers what it covers in front.
  constexpr double kNear = 1e-4;
  auto clampi = [](double x, int lo, int hi) {
    return static_cast<int>(std::clamp(x, static_cast<double>(lo), static_cast<double>(hi)));
  };
  // The box's projection on its own, cut to the frame: a box wholly outside it
  // (the table below the frame, say) covers nothing.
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
  if (!(u1 >= u0) || !(v1 >= v0)) return {};
  PixelRect r;
  r.u0 = clampi(std::floor(u0) - grow_px, 0, k.width);
  r.u1 = clampi(std::ceil(u1) + 1 + grow_px, 0, k.width);
  r.v0 = clampi(std::floor(v0) - grow_px, 0, k.height);
  r.v1 = clampi(std::ceil(v1) + 1 + grow_px, 0, k.height);
  return r.empty() ? PixelRect{} : r;
}

}  // namespace

PixelRect screen_rect(const std::vector<Primitive>& prims, const Eigen::Isometry3d& cam,
                      const Pinhole& k, int grow_px) {
  const Eigen::Isometry3d inv = cam.inverse();
  PixelRect all;
  for (const Primitive& p : prims) {
    const PixelRect r = screen_rect(p, inv, k, grow_px);
    if (r.empty()) continue;
    all = all.empty() ? r
                      : PixelRect{std::min(all.u0, r.u0), std::min(all.v0, r.v0),
                                  std::max(all.u1, r.u1), std::max(all.v1, r.v1)};
  }
  return all;
}

void ray_directions(const Eigen::Matrix3d& R, const Pinhole& k, int v, int u0, int n, double* dx,
                    double* dy, double* dz) {
  // Eigen's (R * Vector3d(x, y, 1)).normalized(), operation for operation: the
  // first two rows as ((r0 x + r1 y) + r2 1) (its packet path), the third as
  // r0 x + (r1 y + r2 1) (its scalar reduction), the squared norm as
  // ((p0^2 + p1^2) + p2^2), then three divisions by its root. camera_test
  // checks every pixel of several frames against the Eigen expression.
  const double y = (v - k.cy) / k.fy;
  const double a1 = R(0, 1) * y, b1 = R(1, 1) * y, c12 = R(2, 1) * y + R(2, 2) * 1.0;
  const double a0 = R(0, 0), b0 = R(1, 0), c0 = R(2, 0), a2 = R(0, 2) * 1.0, b2 = R(1, 2) * 1.0;
  for (int i = 0; i < n; ++i) {
    const double x = (u0 + i - k.cx) / k.fx;
    const double p0 = (a0 * x + a1) + a2, p1 = (b0 * x + b1) + b2, p2 = c0 * x + c12;
    const double len = std::sqrt((p0 * p0 + p1 * p1) + p2 * p2);
    dx[i] = p0 / len;
    dy[i] = p1 / len;
    dz[i] = p2 / len;
  }
}

void ColorCamera::render(const std::vector<Primitive>& prims, const NoiseKey& noise_key,
                         ColorImage* out) const {
  const Pinhole& k = model_.k;
  // Reused between frames: a fresh 23 MB float frame per view was a third of the
  // renderer's time in page faults and clearing.
  thread_local cv::Mat img, blurred;
  // The wall is the same in every frame: a whole frame leaves it in `img`
  // everywhere but where it cast rays (`dirty`), and the next whole frame
  // paints the wall only there (the same pixels as painting it all).
  thread_local bool wall_kept = false;
  thread_local PixelRect dirty;
  if (img.rows != k.height || img.cols != k.width || img.type() != CV_32FC3) wall_kept = false;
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
  // A ray is tested against a primitive only inside the primitive's own
  // screen_rect() (and its bounding sphere's box, as the depth camera's cull):
  // outside, it cannot hit it, so the hits are the same as testing them all.
  // Most of all this skips the table's view box, whose bounding sphere holds the
  // camera but which lies out of the frame.
  ScreenCull cull(prims, pose_, k);
  const Eigen::Isometry3d inv = pose_.inverse();
  std::vector<PixelRect> own(prims.size());
  for (size_t i = 0; i < prims.size(); ++i) own[i] = screen_rect(prims[i], inv, k, 1);
  struct Span {
    int prim, u0, u1;  // tested for u0 <= u < u1
  };
  std::vector<Span> spans;
  thread_local std::vector<double> dx, dy, dz;
  const bool whole = need.u0 == 0 && need.v0 == 0 && need.u1 == k.width && need.v1 == k.height;
  const bool keep = whole && wall_kept;
  for (int v = need.v0; v < need.v1; ++v) {
    auto* px = img.ptr<cv::Vec3f>(v);
    const cv::Vec3f bg = wall(v, k.height);
    const bool row_cast = v >= cast.v0 && v < cast.v1;
    const int c0 = row_cast ? std::max(cast.u0, need.u0) : need.u1,
              c1 = row_cast ? std::min(cast.u1, need.u1) : need.u1;
    // The wall's columns to paint: all of them, or only the last frame's rays'.
    const bool repaint = !keep || (v >= dirty.v0 && v < dirty.v1);
    const int w0 = keep ? dirty.u0 : need.u0, w1 = keep ? dirty.u1 : need.u1;
    if (repaint) {
      for (int u = w0; u < std::min(c0, w1); ++u) px[u] = bg;
      for (int u = std::max(c1, w0); u < w1; ++u) px[u] = bg;
    }
    if (c0 >= c1) continue;
    spans.clear();
    for (int i : cull.row(v)) {
      const PixelRect& r = own[i];
      if (v < r.v0 || v >= r.v1) continue;
      // ScreenCull::covers(i, u) for an integer u: ceil(lo) <= u <= floor(hi).
      const double lo = std::max(std::ceil(cull.u_min(i)), static_cast<double>(r.u0));
      const double hi = std::min(std::floor(cull.u_max(i)) + 1, static_cast<double>(r.u1));
      if (lo < hi) spans.push_back({i, static_cast<int>(lo), static_cast<int>(hi)});
    }
    const int n = c1 - c0;
    dx.resize(n), dy.resize(n), dz.resize(n);
    ray_directions(R, k, v, c0, n, dx.data(), dy.data(), dz.data());
    for (int u = c0; u < c1; ++u) {
      const Eigen::Vector3d d(dx[u - c0], dy[u - c0], dz[u - c0]);
      Hit hit, h;
      double t_max = std::numeric_limits<double>::infinity();
      for (const Span& s : spans) {
        if (u < s.u0 || u >= s.u1) continue;
        if (intersect(prims[s.prim], cull.terms(s.prim), d, t_max, &h)) {
          t_max = h.t;
          hit = h;
          hit.prim = s.prim;
        }
      }
      if (hit.prim < 0) {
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
  wall_kept = whole;
  dirty = cast;
  const cv::Rect roi(frame.u0, frame.v0, frame.u1 - frame.u0, frame.v1 - frame.v0);
  // The blur of a pixel is a fixed function of its place and of the pixels its
  // kernel reads. Where those are all wall, it is the blurred wall frame's pixel
  // (made once per thread by the same call); only the rays' rect grown by the
  // kernel's reach (OpenCV's float kernel: round(8 sigma + 1) | 1 taps) and 1 px
  // more is blurred per frame. A sub-matrix's blur reads its parent's pixels
  // beyond its edge (no BORDER_ISOLATED), so it is the same pixels as the whole
  // frame's blur there (camera_test: crop against whole frame).
  const double sigma = model_.blur_sigma_px;
  const bool blur = sigma > 0;
  thread_local cv::Mat wall_blurred;
  thread_local double wall_sigma = 0;
  if (blur && (wall_blurred.size() != img.size() || wall_sigma != sigma)) {
    cv::Mat plain(k.height, k.width, CV_32FC3);
    for (int v = 0; v < k.height; ++v) {
      auto* px = plain.ptr<cv::Vec3f>(v);
      const cv::Vec3f bg = wall(v, k.height);
      for (int u = 0; u < k.width; ++u) px[u] = bg;
    }
    cv::GaussianBlur(plain, wall_blurred, cv::Size(0, 0), sigma);
    wall_sigma = sigma;
  }
  cv::Rect busy;  // frame pixels blurred now
  if (blur && !cast.empty()) {
    const int reach = (cvRound(sigma * 8 + 1) | 1) / 2 + 1;
    busy = cv::Rect(cast.u0 - reach, cast.v0 - reach, cast.u1 - cast.u0 + 2 * reach,
                    cast.v1 - cast.v0 + 2 * reach) &
           roi;
    if (!busy.empty()) cv::GaussianBlur(img(busy), blurred, cv::Size(0, 0), sigma);
  }
  out->width = roi.width;
  out->height = roi.height;
  out->x0 = roi.x;
  out->y0 = roi.y;
  out->rgb.resize(static_cast<size_t>(roi.width) * roi.height * 3);
  // Read and shot noise, keyed by the pixel's place in the whole sensor frame.
  const KeyedNormals normals(noise_key);
  const float read_var = static_cast<float>(model_.read_noise_dn * model_.read_noise_dn);
  const float gain = static_cast<float>(model_.shot_gain);
  thread_local std::vector<float> deviates;
  deviates.resize(static_cast<size_t>(roi.width) * 3);
  uint8_t* dst = out->rgb.data();
  const int end = roi.x + roi.width;
  for (int y = roi.y; y < roi.y + roi.height; ++y, dst += roi.width * 3) {
    if (model_.noise)
      normals.row(static_cast<uint64_t>(y) * k.width + roi.x, roi.width, deviates.data());
    // Frame columns [x0, x1) of the row from `src` (its column x0).
    auto read = [&](const float* src, int x0, int x1) {
      const int off = (x0 - roi.x) * 3, n = (x1 - x0) * 3;
      if (n <= 0) return;
      if (model_.noise)
        read_out_noisy(src, deviates.data() + off, n, read_var, gain, dst + off);
      else
        read_out(src, n, dst + off);
    };
    const float* whole_row = (blur ? wall_blurred : img).ptr<float>(y);
    if (!blur || y < busy.y || y >= busy.y + busy.height) {
      read(whole_row + 3 * roi.x, roi.x, end);
      continue;
    }
    const int b1 = busy.x + busy.width;
    read(whole_row + 3 * roi.x, roi.x, busy.x);
    read(blurred.ptr<float>(y - busy.y), busy.x, b1);
    read(whole_row + 3 * b1, b1, end);
  }
}

}  // namespace checkout::robot_sim
