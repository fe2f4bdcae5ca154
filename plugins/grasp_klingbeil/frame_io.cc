#include "frame_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "image_files.h"
#include "pcd_reader.h"

namespace checkout::grasp_klingbeil {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void check_size(const std::string& path, long width, long height) {
  if (width < 16 || height < 16 || width > 10000 || height > 10000)
    throw FrameError(path + ": wrong size " + std::to_string(width) + "x" + std::to_string(height) +
                     " (need 16..10000 px per side)");
}

LoadedFrame load_pcd(const std::string& path, bool colour_and_labels) {
  PcdCloud cloud;
  try {
    cloud = read_pcd(path, colour_and_labels);
  } catch (const std::runtime_error& e) {
    throw FrameError(e.what());
  }
  if (cloud.height <= 1) throw FrameError(path + ": point cloud is not organized (height 1)");
  check_size(path, cloud.width, cloud.height);
  LoadedFrame f;
  f.width = cloud.width;
  f.height = cloud.height;
  const size_t n = static_cast<size_t>(f.width) * f.height;
  f.xyz = std::move(cloud.xyz);
  for (size_t i = 0; i < n; ++i) {
    float* p = &f.xyz[3 * i];
    const bool ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && p[2] > 0;
    if (!ok) p[0] = p[1] = p[2] = kNaN;
  }
  f.rgb = std::move(cloud.rgb);
  f.label = std::move(cloud.label);
  return f;
}

LoadedFrame load_depth_image(const std::string& path, const Intrinsics& k) {
  const GrayImage img = read_gray_image(path);
  check_size(path, img.width, img.height);
  LoadedFrame f;
  f.width = img.width;
  f.height = img.height;
  f.intrinsics = k;
  f.xyz.assign(3 * static_cast<size_t>(f.width) * f.height, kNaN);
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const size_t i = static_cast<size_t>(v) * f.width + u;
      const float z = img.is_float ? img.f32[i] : img.u16[i] * 0.001f;  // mm in 16 bits
      if (!(z > 0) || !std::isfinite(z)) continue;
      float* p = &f.xyz[3 * i];
      p[0] = static_cast<float>((u - k.cx) / k.fx) * z;
      p[1] = static_cast<float>((v - k.cy) / k.fy) * z;
      p[2] = z;
    }
  }
  return f;
}

size_t count_valid(const LoadedFrame& f) {
  size_t n = 0;
  for (size_t i = 2; i < f.xyz.size(); i += 3) n += f.xyz[i] > 0;
  return n;
}

}  // namespace

Intrinsics fit_intrinsics(const float* xyz, int width, int height) {
  // Two independent 1-D regressions: u on x/z and v on y/z.
  double su = 0, sa = 0, saa = 0, sua = 0, sv = 0, sb = 0, sbb = 0, svb = 0;
  long n = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float* p = xyz + 3 * (static_cast<size_t>(v) * width + u);
      if (!(p[2] > 0)) continue;
      const double a = p[0] / p[2], b = p[1] / p[2];
      su += u;
      sa += a;
      saa += a * a;
      sua += u * a;
      sv += v;
      sb += b;
      sbb += b * b;
      svb += v * b;
      ++n;
    }
  }
  if (n < 100) throw FrameError("too few valid points to fit intrinsics");
  const double da = n * saa - sa * sa, db = n * sbb - sb * sb;
  if (da <= 0 || db <= 0) throw FrameError("cannot fit intrinsics: points are degenerate");
  Intrinsics k;
  k.fx = (n * sua - sa * su) / da;
  k.cx = (su - k.fx * sa) / n;
  k.fy = (n * svb - sb * sv) / db;
  k.cy = (sv - k.fy * sb) / n;
  if (!(k.fx > 0) || !(k.fy > 0))
    throw FrameError("fitted intrinsics are not a camera (fx or fy <= 0)");
  return k;
}

LoadedFrame load_frame(const std::string& path, const std::optional<Intrinsics>& intrinsics,
                       bool colour_and_labels) {
  if (!std::filesystem::exists(path)) throw FrameError(path + ": no such file");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  LoadedFrame f;
  if (ext == ".pcd") {
    f = load_pcd(path, colour_and_labels);
    if (intrinsics) {
      f.intrinsics = *intrinsics;
    } else {
      if (count_valid(f) == 0) throw FrameError(path + ": no valid depth");
      f.intrinsics = fit_intrinsics(f.xyz.data(), f.width, f.height);
      f.intrinsics_fitted = true;
    }
  } else if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    if (!intrinsics) throw FrameError(path + ": a depth image needs --intrinsics fx,fy,cx,cy");
    f = load_depth_image(path, *intrinsics);
  } else {
    throw FrameError(path + ": unknown file type (need .pcd, .png, .tif or .tiff)");
  }
  if (count_valid(f) == 0) throw FrameError(path + ": no valid depth");
  return f;
}

}  // namespace checkout::grasp_klingbeil
