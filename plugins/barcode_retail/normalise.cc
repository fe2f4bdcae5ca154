#include "normalise.h"

#include "gtin.h"

namespace checkout::barcode_retail {
namespace {

// Code 128's default character set is ISO-8859-1; zbar hands out bytes that it
// failed to convert, so map them to UTF-8 the way ZXing does.
std::string latin1_to_utf8(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

bool valid_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : 4;
    if (n == 4 || i + n >= s.size() + (n == 0)) return false;
    for (size_t k = 1; k <= n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return false;
    i += n + 1;
  }
  return true;
}

void set_ean(NormalisedRead& r, std::string digits13_or_8, const char* symbology) {
  r.symbology = symbology;
  r.has_check = true;
  r.main_text = digits13_or_8;
  r.text = digits13_or_8;
  if (auto g = to_gtin14(digits13_or_8)) {
    r.gtin14 = *g;
    r.check_ok = true;
  }
}

// `lenient`: content that is not valid element strings keeps its raw text and
// counts as checked (GS1-128 carries Code 128's mod-103 check; it just has no GTIN).
void set_gs1(NormalisedRead& r, const std::string& text, const char* symbology, bool decoder_checked, bool lenient) {
  r.symbology = symbology;
  r.has_check = true;
  const auto elements = parse_gs1(text);
  if (!elements) {
    r.text = r.main_text = text;
    r.check_ok = lenient && decoder_checked;
    return;
  }
  r.text = r.main_text = join_gs1(*elements);
  r.check_ok = decoder_checked;
  if (auto gtin = find_ai(*elements, "01")) r.gtin14 = *gtin;
}

}  // namespace

bool is_addon_read(const RawRead& raw) { return raw.format == "EAN-2" || raw.format == "EAN-5"; }

void attach_addon(NormalisedRead& read, const std::string& addon) {
  if (read.symbology.rfind("EAN", 0) != 0 && read.symbology.rfind("UPC", 0) != 0) return;
  read.addon = addon;
  read.text = read.main_text + addon;
}

std::optional<NormalisedRead> normalise(const RawRead& raw) {
  if (is_addon_read(raw)) return std::nullopt;
  NormalisedRead r;
  const std::string& f = raw.format;
  std::string text = raw.text;
  std::string addon;
  // ZXing 1.4 returns "main addon" separated by a space when it read an add-on.
  if (const size_t sp = text.find(' '); sp != std::string::npos && all_digits(text.substr(0, sp)) &&
                                        (f == "EAN-13" || f == "UPC-A" || f == "UPC-E" || f == "EAN-8")) {
    addon = text.substr(sp + 1);
    text = text.substr(0, sp);
  }
  if (f == "EAN-13") {
    set_ean(r, text, text.size() == 13 && text[0] == '0' ? "UPC-A" : "EAN-13");
  } else if (f == "EAN-8") {
    set_ean(r, text, "EAN-8");
  } else if (f == "UPC-A") {
    set_ean(r, text.size() == 12 ? "0" + text : text, "UPC-A");
  } else if (f == "UPC-E") {
    // ZXing gives the 8-digit UPC-E, zbar (with UPC-E enabled) also 8 or the 13-digit expansion.
    if (text.size() == 8) {
      const auto upca = expand_upce(text);
      set_ean(r, upca ? "0" + *upca : text, "UPC-E");
      if (!upca) r.check_ok = false, r.gtin14.clear();
    } else {
      set_ean(r, text.size() == 12 ? "0" + text : text, "UPC-E");
    }
  } else if (f == "DataBar" || f == "DataBarLimited") {
    // ZXing 1.4 drops the AI; zbar and our DataBar Limited decoder keep "01".
    r.symbology = f;
    r.has_check = true;
    const std::string g = text.size() == 14 ? text : text.size() == 16 && text.rfind("01", 0) == 0 ? text.substr(2) : "";
    r.text = r.main_text = g.empty() ? text : "01" + g;
    if (is_valid_gtin(g)) r.gtin14 = g, r.check_ok = true;
  } else if (f == "DataBarExpanded" || f == "DataBar-Exp") {
    set_gs1(r, text, "DataBarExpanded", true, false);
  } else if (f == "ITF" || f == "I2/5") {
    r.text = r.main_text = text;
    if (text.size() == 14) {
      r.symbology = "ITF-14";
      r.has_check = true;
      if (auto g = to_gtin14(text)) r.gtin14 = *g, r.check_ok = true;
    } else {
      r.symbology = "ITF";
      r.has_check = false;
      r.check_ok = all_digits(text);
    }
  } else if (f == "Code128" || f == "CODE-128") {
    if (raw.gs1) {
      set_gs1(r, text, "GS1-128", true, true);
    } else {
      r.symbology = "Code128";
      r.text = r.main_text = valid_utf8(text) ? text : latin1_to_utf8(text);
      r.has_check = true;  // mod-103 symbol check, verified by the decoder
      r.check_ok = true;
    }
  } else {
    return std::nullopt;
  }
  if (!addon.empty()) attach_addon(r, addon);
  return r;
}

}  // namespace checkout::barcode_retail
