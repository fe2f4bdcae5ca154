// ZXing-cpp 1.4 lives alone in this translation unit: its Error.h defines
// FormatError/ChecksumError as macros that collide with zbar.h.
#define ZX_USE_UTF8 1
#include <ZXing/ReadBarcode.h>

#include "decoders.h"

namespace checkout::barcode_retail {

RawReads decode_zxing(const GrayView& image, bool aligned) {
  ZXing::DecodeHints hints;
  hints.setFormats(ZXing::BarcodeFormat::EAN13 | ZXing::BarcodeFormat::EAN8 |
                   ZXing::BarcodeFormat::UPCA | ZXing::BarcodeFormat::UPCE |
                   ZXing::BarcodeFormat::DataBar | ZXing::BarcodeFormat::DataBarExpanded |
                   ZXing::BarcodeFormat::ITF | ZXing::BarcodeFormat::Code128);
  hints.setTryHarder(true);
  hints.setTryRotate(!aligned);
  // Downscaling plus the multi-symbol merge is where 1.4's lineCount() assertion
  // fires; one symbol per call and no downscale makes it rare (not impossible).
  hints.setTryDownscale(false);
  hints.setMaxNumberOfSymbols(1);
  hints.setEanAddOnSymbol(ZXing::EanAddOnSymbol::Read);
  const ZXing::ImageView view(image.data, image.width, image.height, ZXing::ImageFormat::Lum,
                              image.stride);
  RawReads out;
  for (const ZXing::Result& r : ZXing::ReadBarcodes(view, hints)) {
    if (!r.isValid()) continue;
    RawRead read;
    read.decoder = Decoder::kZxing;
    read.format = ZXing::ToString(r.format());
    read.text = r.text();
    read.gs1 = r.contentType() == ZXing::ContentType::GS1;
    const auto& p = r.position();
    for (int i = 0; i < 4; ++i) read.corners[i] = {static_cast<float>(p[i].x), static_cast<float>(p[i].y)};
    out.push_back(std::move(read));
  }
  return out;
}

}  // namespace checkout::barcode_retail
