// libFuzzer target: grasp_klingbeil's frame loader (PCD by its own reader, 16-bit
// PNG and float TIFF through libpng/libtiff). Byte 0 picks the file type, byte 1 whether
// intrinsics are given; the rest is the file. A bad file must be a FrameError.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "frame_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace checkout::grasp_klingbeil;
  if (size < 2) return 0;
  static const char* kExt[] = {".pcd", ".png", ".tif"};
  static const std::string base = "/tmp/checkout-frame-fuzz-" + std::to_string(::getpid());
  const std::string path = base + kExt[data[0] % 3];
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data + 2), static_cast<std::streamsize>(size - 2));
  std::optional<Intrinsics> k;
  if (data[1] & 1) {
    k.emplace();
    k->fx = k->fy = 525;
    k->cx = 319.5;
    k->cy = 239.5;
  }
  try {
    const LoadedFrame f = load_frame(path, k);
    if (f.xyz.size() != 3 * static_cast<std::size_t>(f.width) * f.height) __builtin_trap();
  } catch (const FrameError&) {
  }
  ::unlink(path.c_str());
  return 0;
}
