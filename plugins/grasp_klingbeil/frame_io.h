// Reading depth frames from files: organized PCD clouds, 16-bit PNG depth (mm) and
// 32-bit float TIFF depth (m).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_FRAME_IO_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_FRAME_IO_H_

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner.h"

namespace checkout::grasp_klingbeil {

/// A frame read from a file, owning its buffers.
struct LoadedFrame {
  int width = 0, height = 0;
  std::vector<float> xyz;       ///< width*height*3, NaN = no depth
  std::vector<uint8_t> rgb;     ///< width*height*3 or empty
  std::vector<uint32_t> label;  ///< per-pixel label field (mOSD) or empty
  Intrinsics intrinsics;
  bool intrinsics_fitted = false;  ///< fitted from the cloud (none were given)

  DepthFrameView view() const { return {width, height, xyz.data(), intrinsics, Eigen::Isometry3d::Identity()}; }
};

/// A file that cannot be used; what() is one line naming the file and the problem.
struct FrameError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads `path`: .pcd by read_pcd (must be organized; without `intrinsics` they
/// are fitted to the points), .png (16-bit, mm) or .tif/.tiff (16-bit mm or
/// 32-bit float m) by read_gray_image, which need `intrinsics`.
/// Without `colour_and_labels` a PCD's rgb and label fields are not read (rgb,
/// label stay empty): a one-shot tool that draws nothing saves their first touch.
/// @throws FrameError on a missing or unreadable file, an unorganized cloud, a
///   wrong size or pixel type, missing intrinsics, or no valid depth.
LoadedFrame load_frame(const std::string& path, const std::optional<Intrinsics>& intrinsics,
                       bool colour_and_labels = true);

/// Least-squares pinhole fit u = fx x/z + cx, v = fy y/z + cy over valid pixels.
/// @throws FrameError when fewer than 100 pixels have depth.
Intrinsics fit_intrinsics(const float* xyz, int width, int height);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_FRAME_IO_H_
