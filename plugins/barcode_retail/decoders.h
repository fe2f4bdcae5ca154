#ifndef CHECKOUT_BARCODE_RETAIL_DECODERS_H_
#define CHECKOUT_BARCODE_RETAIL_DECODERS_H_

#include <cstdint>

#include "raw_read.h"

namespace checkout::barcode_retail {

/// A borrowed 8-bit grey image, row-major.
struct GrayView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0, stride = 0;
};

/// Decodes the retail symbologies in `image` with ZXing-cpp 1.4 (linear formats
/// only, one symbol, tryHarder; also turned 90 deg unless `aligned`, i.e. the
/// caller already turned the bars upright). May abort the process on some inputs (a known
/// assertion in ZXing 1.4): call it only inside a worker process.
/// @pre image.data != nullptr, width, height > 0.
RawReads decode_zxing(const GrayView& image, bool aligned);

/// Decodes the retail symbologies in `image` with zbar 0.23 (EAN/UPC with
/// add-ons, DataBar, DataBar Expanded, ITF, Code 128). Scans every `density`-th
/// row and column, or rows only when `aligned`. Thread-compatible.
/// @pre image.data != nullptr, width, height > 0, density >= 1.
RawReads decode_zbar(const GrayView& image, bool aligned, int density = 1);

/// Dispatches to decode_zxing or decode_zbar (`zbar_density`: zbar's `density`).
RawReads decode_with(Decoder decoder, const GrayView& image, bool aligned, int zbar_density = 1);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_DECODERS_H_
