#ifndef CHECKOUT_BARCODE_RETAIL_RAW_READ_H_
#define CHECKOUT_BARCODE_RETAIL_RAW_READ_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace checkout::barcode_retail {

/// Which library produced a read.
/// kOwnLimited is our own GS1 DataBar Limited decoder (databar_limited.h), run
/// in the host: neither library reads that symbology.
enum class Decoder : uint8_t { kZxing = 0, kZbar = 1, kOwnLimited = 2 };

/// Name of a decoder for reports ("zxing", "zbar", "limited").
inline const char* decoder_name(Decoder d) {
  return d == Decoder::kZxing ? "zxing" : d == Decoder::kZbar ? "zbar" : "limited";
}

/// A 2-D point in pixels (u = column, v = row).
struct Point {
  float u = 0, v = 0;
};

/// One symbol exactly as a decoder library reported it, before normalisation.
/// Crosses the worker pipe, so it holds plain data only.
struct RawRead {
  Decoder decoder = Decoder::kZxing;
  /// Library's own symbology name: ZXing's ToString(BarcodeFormat) or zbar's
  /// zbar_get_symbol_name(), e.g. "EAN-13", "DataBarExpanded", "I2/5".
  std::string format;
  /// Decoded text, UTF-8, as the library returned it.
  std::string text;
  /// True when the library marked the content as GS1 element strings.
  bool gs1 = false;
  /// Symbol outline in the pixels of the image the library saw; clockwise
  /// from top-left as far as the library knows it.
  std::array<Point, 4> corners{};
};

using RawReads = std::vector<RawRead>;

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_RAW_READ_H_
