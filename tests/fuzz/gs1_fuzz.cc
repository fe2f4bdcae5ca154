// libFuzzer target: GTIN and GS1 parsing and the normalisation of decoder reads.
// Byte 0 picks the decoder, the GS1 flag and the library's format name; the
// rest is the decoded text.

#include <cstddef>
#include <cstdint>
#include <string>

#include "gtin.h"
#include "normalise.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace checkout::barcode_retail;
  if (size < 1) return 0;
  static const char* kFormats[] = {
      "EAN-13", "EAN-8",   "UPC-A",    "UPC-E", "DataBar", "DataBarExpanded", "DataBar-Exp", "ITF",
      "I2/5",   "Code128", "CODE-128", "EAN-2", "EAN-5",   "QRCode",          "ISBN-13",     ""};
  RawRead raw;
  raw.decoder = (data[0] & 0x80) ? Decoder::kZbar : Decoder::kZxing;
  raw.gs1 = (data[0] & 0x40) != 0;
  raw.format = kFormats[data[0] % 16];
  raw.text.assign(reinterpret_cast<const char*>(data + 1), size - 1);

  if (auto r = normalise(raw)) {
    if (!r->gtin14.empty() && !is_valid_gtin(r->gtin14)) __builtin_trap();
    attach_addon(*r, raw.text.substr(0, 5));
  }
  (void)is_addon_read(raw);

  const std::string& t = raw.text;
  if (auto g = to_gtin14(t)) {
    if (g->size() != 14 || !is_valid_gtin(*g)) __builtin_trap();
  }
  (void)expand_upce(t);
  if (all_digits(t)) (void)gs1_check_digit(t);
  if (auto elements = parse_gs1(t)) {
    const std::string joined = join_gs1(*elements);
    // What join_gs1 writes, parse_gs1 must read back to the same elements.
    if (parse_gs1(joined) != elements) __builtin_trap();
    (void)find_ai(*elements, "01");
  }
  return 0;
}
