// The barcode_retail plugin: the C ABI of checkout/plugin.h over Reader.
#include <opencv2/imgproc.hpp>

#include "checkout/plugin.h"
#include "checkout/plugin_guard.h"
#include "reader.h"
#include "worker_protocol.h"

namespace checkout::barcode_retail {
namespace {

struct Instance : sdk::Instance {
  explicit Instance(const char* config_json) : reader(parse_config(config_json)) {}
  Reader reader;
  cv::Mat gray;  // the last image's grey copy, its buffer reused by the next
};

// The image as grey; an RGB image is converted into `buffer` (reused between
// calls: a fresh 2 MP grey image per view was mapped and unmapped each time).
cv::Mat to_gray(const checkout_color_image& image, cv::Mat& buffer) {
  if (!image.data || image.width == 0 || image.height == 0)
    throw sdk::InvalidInput("barcode_retail: empty image (no data or zero size)");
  if (image.format != CHECKOUT_PIXEL_GRAY8 && image.format != CHECKOUT_PIXEL_RGB8)
    throw sdk::InvalidInput("barcode_retail: unknown pixel format " + std::to_string(image.format));
  if (image.stride < image.width * static_cast<uint32_t>(image.format))
    throw sdk::InvalidInput("barcode_retail: stride " + std::to_string(image.stride) +
                            " < width * bytes per pixel");
  if (static_cast<uint64_t>(image.width) * image.height > kMaxPixels)
    throw sdk::InvalidInput("barcode_retail: image larger than 8 MP");
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  if (image.format == CHECKOUT_PIXEL_GRAY8)
    return cv::Mat(h, w, CV_8UC1, const_cast<uint8_t*>(image.data), image.stride);
  cv::cvtColor(cv::Mat(h, w, CV_8UC3, const_cast<uint8_t*>(image.data), image.stride), buffer,
               cv::COLOR_RGB2GRAY);
  return buffer;
}

checkout_status read(void* self, const checkout_color_image* image, checkout_barcode* out,
                     uint32_t capacity, uint32_t* count) {
  return sdk::guard(self, [&] {
    if (!image || !count || (capacity > 0 && !out))
      throw sdk::InvalidInput("barcode_retail: null argument to read");
    auto& inst = sdk::self_as<Instance>(self);
    const ReadResult r = inst.reader.read(to_gray(*image, inst.gray));
    inst.last_report = r.report_json;
    *count = static_cast<uint32_t>(r.symbols.size());
    if (r.symbols.size() > capacity) {
      inst.last_error = "barcode_retail: " + std::to_string(r.symbols.size()) +
                        " symbols, capacity " + std::to_string(capacity);
      return CHECKOUT_ERR_CAPACITY;
    }
    for (size_t i = 0; i < r.symbols.size(); ++i) {
      const Symbol& s = r.symbols[i];
      checkout_barcode& b = out[i];
      sdk::copy_cstr(b.text, sizeof b.text, s.judged.read.text);
      sdk::copy_cstr(b.symbology, sizeof b.symbology, s.judged.read.symbology);
      sdk::copy_cstr(b.gtin14, sizeof b.gtin14, s.judged.read.gtin14);
      for (int k = 0; k < 4; ++k)
        b.corners[k][0] = s.corners[k].u, b.corners[k][1] = s.corners[k].v;
      b.verdict = s.judged.verdict;
      b.confirmations = s.judged.confirmations;
    }
    return CHECKOUT_OK;
  });
}

const checkout_barcode_reader_ops kOps = {&read};

const checkout_plugin kPlugin = {
    CHECKOUT_ABI_MAJOR,
    CHECKOUT_ABI_MINOR,
    sizeof(checkout_plugin),
    CHECKOUT_KIND_BARCODE_READER,
    "barcode_retail",
    "0.1.0",
    &sdk::create_guarded<Instance>,
    &sdk::destroy_instance,
    &sdk::last_error_of,
    &sdk::last_report_of,
    nullptr,
    &kOps,
    nullptr,
};

}  // namespace
}  // namespace checkout::barcode_retail

extern "C" CHECKOUT_EXPORT const checkout_plugin* checkout_plugin_entry(uint32_t host_abi_major) {
  return host_abi_major == CHECKOUT_ABI_MAJOR ? &checkout::barcode_retail::kPlugin : nullptr;
}
