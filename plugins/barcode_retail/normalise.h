#ifndef CHECKOUT_BARCODE_RETAIL_NORMALISE_H_
#define CHECKOUT_BARCODE_RETAIL_NORMALISE_H_

#include <optional>
#include <string>

#include "raw_read.h"

namespace checkout::barcode_retail {

/// A decoder result in one convention for both libraries.
struct NormalisedRead {
  /// Text in the convention of the expected-result files (ZXing-cpp 3.x):
  /// EAN/UPC as 13 digits (UPC-E expanded), EAN-8 as 8, add-on digits appended,
  /// DataBar as "01"+GTIN-14, GS1 element strings concatenated without separators.
  std::string text;
  /// The main symbol's text without add-on (equal to `text` when no add-on).
  std::string main_text;
  /// Add-on digits (EAN-2/EAN-5), or "".
  std::string addon;
  /// plugin.h names: "EAN-13", "EAN-8", "UPC-A", "UPC-E", "DataBar",
  /// "DataBarExpanded", "ITF", "ITF-14", "Code128", "GS1-128".
  std::string symbology;
  /// GTIN-14 with a verified check digit when the symbol carries a GTIN, else "".
  std::string gtin14;
  /// True when the symbol type defines a check digit over its data (EAN/UPC,
  /// ITF-14, DataBar, GS1 AI 00/01/02) or an internal checksum the decoder
  /// verified (Code 128, DataBar Expanded). Plain ITF of other lengths has none.
  bool has_check = false;
  /// True when that check passed (always true for decoder-verified checksums).
  bool check_ok = false;
};

/// Normalises one raw read. Returns nullopt for add-on-only reads (zbar reports
/// EAN-2/EAN-5 as separate symbols; see attach_addon) and for formats outside
/// the retail set. A read whose text does not parse (e.g. a GS1 symbol with an
/// unknown AI, a UPC-E with a bad number system) is returned with check_ok = false.
std::optional<NormalisedRead> normalise(const RawRead& raw);

/// True when `raw` is a separate EAN-2/EAN-5 add-on (zbar); its digits go to
/// the EAN/UPC symbol beside it.
bool is_addon_read(const RawRead& raw);

/// Appends add-on digits to an EAN/UPC read (no-op for other symbologies).
void attach_addon(NormalisedRead& read, const std::string& addon);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_NORMALISE_H_
