// Depth images in and the overlay PNG out, with libpng and libtiff directly:
// OpenCV's imgcodecs (Debian's is built with GDAL) loads ~120 shared libraries,
// most of checkout-grasp's start-up.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_IMAGE_FILES_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_IMAGE_FILES_H_

#include <cstdint>
#include <string>
#include <vector>

namespace checkout::grasp_klingbeil {

/// One-channel image read from a file: 16-bit unsigned or 32-bit float samples.
struct GrayImage {
  int width = 0, height = 0;
  bool is_float = false;
  std::vector<uint16_t> u16;  ///< row-major, when !is_float
  std::vector<float> f32;     ///< row-major, when is_float
};

/// Reads a one-channel PNG (16-bit) or TIFF (16-bit unsigned or 32-bit float,
/// stored in strips, any compression libtiff knows).
/// @throws FrameError (frame_io.h) naming the file and what is wrong with it:
///   unreadable, not one channel, another sample format, tiled TIFF.
GrayImage read_gray_image(const std::string& path);

/// Writes an 8-bit RGB PNG; `rgb` holds width*height*3 bytes, row-major.
/// @throws FrameError when the file cannot be written.
void write_rgb_png(const std::string& path, int width, int height, const uint8_t* rgb);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_IMAGE_FILES_H_
