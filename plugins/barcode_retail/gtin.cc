#include "gtin.h"

#include <algorithm>
#include <stdexcept>

namespace checkout::barcode_retail {

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

char gs1_check_digit(std::string_view data) {
  if (!all_digits(data)) throw std::invalid_argument("gs1_check_digit: need digits, got '" + std::string(data) + "'");
  int sum = 0;
  int weight = 3;
  for (auto it = data.rbegin(); it != data.rend(); ++it) {
    sum += (*it - '0') * weight;
    weight = 4 - weight;
  }
  return static_cast<char>('0' + (10 - sum % 10) % 10);
}

bool is_valid_gtin(std::string_view code) {
  const size_t n = code.size();
  if (!(n == 8 || n == 12 || n == 13 || n == 14) || !all_digits(code)) return false;
  return gs1_check_digit(code.substr(0, n - 1)) == code.back();
}

std::optional<std::string> to_gtin14(std::string_view code) {
  if (!is_valid_gtin(code)) return std::nullopt;
  return std::string(14 - code.size(), '0') + std::string(code);
}

std::optional<std::string> expand_upce(std::string_view upce) {
  if (upce.size() != 8 || !all_digits(upce) || (upce[0] != '0' && upce[0] != '1')) return std::nullopt;
  const std::string_view p = upce.substr(1, 6);
  std::string body;  // manufacturer (5) + product (5)
  switch (p[5]) {
    case '0': case '1': case '2':
      body = std::string(p.substr(0, 2)) + p[5] + "0000" + std::string(p.substr(2, 3));
      break;
    case '3':
      body = std::string(p.substr(0, 3)) + "00000" + std::string(p.substr(3, 2));
      break;
    case '4':
      body = std::string(p.substr(0, 4)) + "00000" + p[4];
      break;
    default:
      body = std::string(p.substr(0, 5)) + "0000" + p[5];
  }
  std::string upca = std::string(1, upce[0]) + body + upce[7];
  if (!is_valid_gtin(upca)) return std::nullopt;
  return upca;
}

namespace {

struct AiSpec {
  int ai_len;     // digits of the AI itself
  int value_len;  // fixed value length, or 0 when variable
  int max_len;    // maximum value length
};

// GS1 General Specifications, section 3.2 (AIs used on retail items and cases).
std::optional<AiSpec> ai_spec(std::string_view s) {
  if (s.size() < 2 || !all_digits(s.substr(0, 2))) return std::nullopt;
  const int two = (s[0] - '0') * 10 + (s[1] - '0');
  switch (two) {
    case 0: return AiSpec{2, 18, 18};
    case 1: case 2: case 3: return AiSpec{2, 14, 14};
    case 4: return AiSpec{2, 16, 16};
    case 11: case 12: case 13: case 15: case 16: case 17: return AiSpec{2, 6, 6};
    case 10: case 21: case 22: return AiSpec{2, 0, 20};
    case 20: return AiSpec{2, 2, 2};
    case 30: case 37: return AiSpec{2, 0, 8};
    case 23: case 24: case 25: return AiSpec{3, 0, 30};
    case 31: case 32: case 33: case 34: case 35: case 36: return AiSpec{4, 6, 6};
    case 39: {
      if (s.size() < 3) return std::nullopt;
      const char k = s[2];
      if (k == '0' || k == '2') return AiSpec{4, 0, 15};
      if (k == '1' || k == '3') return AiSpec{4, 0, 18};
      if (k == '4') return AiSpec{4, 4, 4};
      if (k == '5') return AiSpec{4, 6, 6};
      return std::nullopt;
    }
    case 40: return AiSpec{3, 0, 30};
    case 41: return AiSpec{3, 13, 13};
    case 42: {
      if (s.size() < 3) return std::nullopt;
      const char k = s[2];
      if (k == '0') return AiSpec{3, 0, 20};
      if (k == '1') return AiSpec{3, 0, 12};
      if (k == '2' || k == '4' || k == '6') return AiSpec{3, 0, 3};
      if (k == '3' || k == '5') return AiSpec{3, 0, 15};
      return std::nullopt;
    }
    case 70: case 71: case 72: case 80: case 81: case 82: return AiSpec{4, 0, 30};
    default:
      if (two >= 90) return AiSpec{2, 0, 90};
      return std::nullopt;
  }
}

bool check_digit_ok(std::string_view ai, std::string_view value) {
  if (ai != "00" && ai != "01" && ai != "02") return true;
  return all_digits(value) && gs1_check_digit(value.substr(0, value.size() - 1)) == value.back();
}

// GS1 element values use printable ASCII only (the 82-character set is a subset);
// a GS or NUL inside one made the joined text parse differently (found by
// tests/fuzz/gs1_fuzz). A space is outside the 82 but printed on labels
// (rssexpandedstacked-1/47.png: lot "1098 1234") and round-trips.
bool printable_value(std::string_view value) {
  return std::all_of(value.begin(), value.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
}

}  // namespace

std::optional<std::vector<Gs1Element>> parse_gs1(std::string_view text) {
  constexpr char kGs = '\x1d';
  std::vector<Gs1Element> out;
  size_t i = 0;
  while (i < text.size() && text[i] == kGs) ++i;  // a leading FNC1
  if (i < text.size() && text[i] == '(') {
    while (i < text.size()) {
      if (text[i] != '(') return std::nullopt;
      const size_t close = text.find(')', i);
      if (close == std::string_view::npos) return std::nullopt;
      Gs1Element e{std::string(text.substr(i + 1, close - i - 1)), {}};
      const size_t next = text.find('(', close);
      e.value = std::string(text.substr(close + 1, (next == std::string_view::npos ? text.size() : next) - close - 1));
      const auto spec = ai_spec(e.ai);
      if (!spec || static_cast<int>(e.ai.size()) != spec->ai_len || !all_digits(e.ai) || e.value.empty() ||
          (spec->value_len && static_cast<int>(e.value.size()) != spec->value_len) ||
          static_cast<int>(e.value.size()) > spec->max_len || !printable_value(e.value) ||
          !check_digit_ok(e.ai, e.value))
        return std::nullopt;
      out.push_back(std::move(e));
      i = next == std::string_view::npos ? text.size() : next;
    }
    return out.empty() ? std::nullopt : std::optional(out);
  }
  while (i < text.size()) {
    const auto spec = ai_spec(text.substr(i));
    if (!spec || i + spec->ai_len > text.size() || !all_digits(text.substr(i, spec->ai_len))) return std::nullopt;
    Gs1Element e{std::string(text.substr(i, spec->ai_len)), {}};
    i += spec->ai_len;
    if (spec->value_len) {
      if (i + spec->value_len > text.size()) return std::nullopt;
      e.value = std::string(text.substr(i, spec->value_len));
      i += spec->value_len;
    } else {
      const size_t gs = text.find(kGs, i);
      const size_t end = gs == std::string_view::npos ? text.size() : gs;
      e.value = std::string(text.substr(i, end - i));
      i = end;
    }
    if (i < text.size() && text[i] == kGs) ++i;
    if (e.value.empty() || static_cast<int>(e.value.size()) > spec->max_len || !printable_value(e.value) ||
        !check_digit_ok(e.ai, e.value))
      return std::nullopt;
    out.push_back(std::move(e));
  }
  return out.empty() ? std::nullopt : std::optional(out);
}

bool gs1_predefined_length(std::string_view ai) {
  if (ai.size() < 2) return false;
  static constexpr std::string_view kPrefixes[] = {"00", "01", "02", "03", "04", "11", "12", "13", "14", "15", "16",
                                                   "17", "18", "19", "20", "31", "32", "33", "34", "35", "36", "41"};
  for (auto p : kPrefixes)
    if (ai.substr(0, 2) == p) return true;
  return false;
}

std::string join_gs1(const std::vector<Gs1Element>& elements) {
  std::string s;
  for (size_t i = 0; i < elements.size(); ++i) {
    s += elements[i].ai + elements[i].value;
    if (i + 1 < elements.size() && !gs1_predefined_length(elements[i].ai)) s += '\x1d';
  }
  return s;
}

std::optional<std::string> find_ai(const std::vector<Gs1Element>& elements, std::string_view ai) {
  for (const auto& e : elements)
    if (e.ai == ai) return e.value;
  return std::nullopt;
}

}  // namespace checkout::barcode_retail
