// A reader for organized PCD files (ascii, binary, binary_compressed), so that the
// tools need no PCL I/O (which pulls in VTK): only the fields the planner uses.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PCD_READER_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PCD_READER_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace checkout::grasp_klingbeil {

/// The fields of a PCD file the planner uses, per point in file order.
struct PcdCloud {
  int width = 0, height = 0;
  std::vector<float> xyz;       ///< 3 per point (as stored, NaN kept)
  std::vector<uint8_t> rgb;     ///< 3 per point, empty without an rgb/rgba field
  std::vector<uint32_t> label;  ///< empty without a label field
};

/// Reads `path`. x, y, z must be 4-byte floats; rgb/rgba 4 bytes (packed
/// 0x00RRGGBB, float or unsigned); label an unsigned or signed integer of 4 bytes.
/// @throws std::runtime_error naming the file and the problem (missing file,
///   malformed header, unsupported field type, truncated or corrupt data).
/// Without `colour_and_label` those fields are skipped (rgb, label stay empty).
PcdCloud read_pcd(const std::string& path, bool colour_and_label = true);

/// LZF decompression (the PCD binary_compressed codec).
/// @returns false if `in` is corrupt or does not decompress to exactly out_size bytes.
bool lzf_decompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size);

/// The same, handing the output on in pieces through a 64 KiB window instead of
/// one out_size buffer: sink(data, offset, length) receives output bytes
/// [offset, offset + length), in order; every piece but the last starts and ends
/// at a multiple of 4. Nothing is handed on past a corrupt token.
/// @returns false if `in` is corrupt or does not decompress to exactly out_size bytes.
bool lzf_decompress_stream(const uint8_t* in, size_t in_size, size_t out_size,
                           const std::function<void(const uint8_t*, size_t, size_t)>& sink);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PCD_READER_H_
