#include <zbar.h>

#include <algorithm>
#include <memory>

#include "decoders.h"

namespace checkout::barcode_retail {
// zbar.h declares its C API inside namespace zbar when compiled as C++.
using namespace zbar;
namespace {

struct ScannerDeleter {
  void operator()(zbar_image_scanner_t* s) const { zbar_image_scanner_destroy(s); }
};
struct ImageDeleter {
  void operator()(zbar_image_t* i) const { zbar_image_destroy(i); }
};

std::unique_ptr<zbar_image_scanner_t, ScannerDeleter> make_scanner(bool aligned, int density) {
  std::unique_ptr<zbar_image_scanner_t, ScannerDeleter> s(zbar_image_scanner_create());
  zbar_image_scanner_set_config(s.get(), ZBAR_NONE, ZBAR_CFG_ENABLE, 0);
  for (zbar_symbol_type_t t : {ZBAR_EAN13, ZBAR_EAN8, ZBAR_UPCA, ZBAR_UPCE, ZBAR_EAN2, ZBAR_EAN5,
                               ZBAR_I25, ZBAR_DATABAR, ZBAR_DATABAR_EXP, ZBAR_CODE128}) {
    zbar_image_scanner_set_config(s.get(), t, ZBAR_CFG_ENABLE, 1);
  }
  // Code 128 text is ISO-8859-1: take the bytes, normalise() converts them.
  zbar_image_scanner_set_config(s.get(), ZBAR_CODE128, ZBAR_CFG_BINARY, 1);
  zbar_image_scanner_set_config(s.get(), ZBAR_NONE, ZBAR_CFG_POSITION, 1);
  // X density = vertical scan lines: useless when the bars already stand upright.
  zbar_image_scanner_set_config(s.get(), ZBAR_NONE, ZBAR_CFG_X_DENSITY, aligned ? 0 : density);
  zbar_image_scanner_set_config(s.get(), ZBAR_NONE, ZBAR_CFG_Y_DENSITY, density);
  return s;
}

void append_symbol(const zbar_symbol_t* sym, RawReads& out) {
  RawRead read;
  read.decoder = Decoder::kZbar;
  read.format = zbar_get_symbol_name(zbar_symbol_get_type(sym));
  read.text.assign(zbar_symbol_get_data(sym), zbar_symbol_get_data_length(sym));
  read.gs1 = (zbar_symbol_get_modifiers(sym) & (1u << ZBAR_MOD_GS1)) != 0;
  // zbar's location is the set of scan-line hits; its bounding box is the outline.
  const unsigned n = zbar_symbol_get_loc_size(sym);
  if (n > 0) {
    float u0 = 1e9f, v0 = 1e9f, u1 = -1e9f, v1 = -1e9f;
    for (unsigned i = 0; i < n; ++i) {
      const float u = static_cast<float>(zbar_symbol_get_loc_x(sym, i));
      const float v = static_cast<float>(zbar_symbol_get_loc_y(sym, i));
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    read.corners = {Point{u0, v0}, Point{u1, v0}, Point{u1, v1}, Point{u0, v1}};
  }
  out.push_back(std::move(read));
}

}  // namespace

RawReads decode_zbar(const GrayView& image, bool aligned, int density) {
  auto scanner = make_scanner(aligned, std::max(density, 1));
  std::unique_ptr<zbar_image_t, ImageDeleter> img(zbar_image_create());
  zbar_image_set_format(img.get(), zbar_fourcc('Y', '8', '0', '0'));
  zbar_image_set_size(img.get(), static_cast<unsigned>(image.width),
                      static_cast<unsigned>(image.height));
  // zbar wants a packed buffer; copy rows when the view has padding.
  std::string packed;
  const uint8_t* data = image.data;
  if (image.stride != image.width) {
    packed.resize(static_cast<size_t>(image.width) * image.height);
    for (int y = 0; y < image.height; ++y)
      std::copy_n(image.data + static_cast<size_t>(y) * image.stride, image.width,
                  packed.data() + static_cast<size_t>(y) * image.width);
    data = reinterpret_cast<const uint8_t*>(packed.data());
  }
  zbar_image_set_data(img.get(), data, static_cast<unsigned long>(image.width) * image.height,
                      nullptr);
  RawReads out;
  if (zbar_scan_image(scanner.get(), img.get()) <= 0) return out;
  for (const zbar_symbol_t* sym = zbar_image_first_symbol(img.get()); sym;
       sym = zbar_symbol_next(sym)) {
    if (zbar_symbol_get_type(sym) == ZBAR_COMPOSITE) {
      // Main symbol and add-on arrive as components; keep them as separate reads.
      for (const zbar_symbol_t* c = zbar_symbol_first_component(sym); c; c = zbar_symbol_next(c))
        append_symbol(c, out);
    } else {
      append_symbol(sym, out);
    }
  }
  return out;
}

RawReads decode_with(Decoder decoder, const GrayView& image, bool aligned, int zbar_density) {
  return decoder == Decoder::kZxing ? decode_zxing(image, aligned)
                                    : decode_zbar(image, aligned, zbar_density);
}

}  // namespace checkout::barcode_retail
