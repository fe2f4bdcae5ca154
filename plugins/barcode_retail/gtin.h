#ifndef CHECKOUT_BARCODE_RETAIL_GTIN_H_
#define CHECKOUT_BARCODE_RETAIL_GTIN_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace checkout::barcode_retail {

/// True when `s` is non-empty and holds only ASCII digits.
bool all_digits(std::string_view s);

/// The GS1 mod-10 check digit ('0'..'9') for `data` (the digits *without* the
/// check digit): weights 3,1,3,... from the rightmost data digit. Shared by
/// GTIN-8/12/13/14, SSCC and ITF-14.
/// @throws std::invalid_argument if `data` is empty or not all digits.
char gs1_check_digit(std::string_view data);

/// True when `code` is a GTIN-8, -12, -13 or -14 (8/12/13/14 digits) whose last
/// digit is the correct GS1 check digit.
bool is_valid_gtin(std::string_view code);

/// `code` right-justified in 14 digits, when it is a valid GTIN-8/12/13/14;
/// nullopt otherwise (wrong length, non-digit, wrong check digit).
std::optional<std::string> to_gtin14(std::string_view code);

/// Expands an 8-digit UPC-E (number system, 6 payload digits, check digit) to its
/// 12-digit UPC-A, keeping the check digit; nullopt if `upce` is not 8 digits,
/// the number system is not 0 or 1, or the check digit is wrong.
std::optional<std::string> expand_upce(std::string_view upce);

/// One GS1 element string: application identifier and its value.
struct Gs1Element {
  std::string ai;
  std::string value;
  bool operator==(const Gs1Element&) const = default;
};

/// Parses GS1 element strings in any of the forms decoders emit:
/// "(01)09501101530008(17)201231" (human-readable), or concatenated AIs with
/// ASCII GS (0x1D) or nothing after variable-length fields (a variable field
/// without GS runs to the end). AI lengths and fixed value lengths follow the
/// GS1 General Specifications table. nullopt if an AI is unknown, a fixed field
/// is short, or AI 00/01/02 values fail their check digit.
std::optional<std::vector<Gs1Element>> parse_gs1(std::string_view text);

/// True when the AI's first two digits are in the GS1 table of predefined
/// lengths (00-04, 11-20, 31-36, 41): no FNC1 follows such an element.
bool gs1_predefined_length(std::string_view ai);

/// Element strings concatenated without parentheses, with ASCII GS (0x1D) where
/// the symbol carries FNC1: after every element not of predefined length except
/// the last (e.g. "0109501101530008" "10ABC" GS "21123"). This is the form of
/// the expected-result files (ZXing-cpp 3.x text).
std::string join_gs1(const std::vector<Gs1Element>& elements);

/// Value of AI `ai` among `elements`, or nullopt.
std::optional<std::string> find_ai(const std::vector<Gs1Element>& elements, std::string_view ai);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_GTIN_H_
