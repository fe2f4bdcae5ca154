#include "gtin.h"

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

TEST(BarcodeRetailGtinCheckDigit, KnownCodesOfEveryLength) {
  EXPECT_EQ(gs1_check_digit("9638507"), '4');        // GTIN-8 96385074
  EXPECT_EQ(gs1_check_digit("03600029145"), '2');    // GTIN-12 036000291452
  EXPECT_EQ(gs1_check_digit("400638133393"), '1');   // GTIN-13 4006381333931
  EXPECT_EQ(gs1_check_digit("3071234500001"), '0');  // GTIN-14 (ITF-14) 30712345000010
  EXPECT_EQ(gs1_check_digit("0000000000000"), '0');
}

TEST(BarcodeRetailGtinCheckDigit, RejectsNonDigits) {
  EXPECT_THROW(gs1_check_digit("12a4"), std::invalid_argument);
  EXPECT_THROW(gs1_check_digit(""), std::invalid_argument);
}

TEST(BarcodeRetailGtinValid, WrongCheckDigitIsRejected) {
  EXPECT_TRUE(is_valid_gtin("4006381333931"));
  EXPECT_FALSE(is_valid_gtin("4006381333932"));
  EXPECT_FALSE(is_valid_gtin("96385075"));
  EXPECT_FALSE(is_valid_gtin("036000291453"));
  EXPECT_FALSE(is_valid_gtin("30712345000011"));
  EXPECT_FALSE(is_valid_gtin("123456789"));      // no GTIN has 9 digits
  EXPECT_FALSE(is_valid_gtin("40063813339 1"));  // non-digit
}

TEST(BarcodeRetailGtin14, RightJustifiesEveryLength) {
  EXPECT_EQ(to_gtin14("96385074"), "00000096385074");
  EXPECT_EQ(to_gtin14("036000291452"), "00036000291452");
  EXPECT_EQ(to_gtin14("4006381333931"), "04006381333931");
  EXPECT_EQ(to_gtin14("30712345000010"), "30712345000010");
  EXPECT_EQ(to_gtin14("4006381333930"), std::nullopt);
}

TEST(BarcodeRetailUpcE, ExpandsEachLastDigitRule) {
  EXPECT_EQ(expand_upce("02400006"), "024000000006");  // last digit 0..2: MMX0000PPP
  EXPECT_EQ(expand_upce("04252614"), "042100005264");
  EXPECT_EQ(expand_upce("01234531"), "012300000451");  // 3: MMM00000PP
  EXPECT_EQ(expand_upce("01234543"), "012340000053");  // 4: MMMM00000P
  EXPECT_EQ(expand_upce("01234565"), "012345000065");  // 5..9: MMMMM0000X
  EXPECT_EQ(expand_upce("00123457"), "001234000057");
}

TEST(BarcodeRetailUpcE, RejectsBadNumberSystemAndCheckDigit) {
  EXPECT_EQ(expand_upce("21234565"), std::nullopt);
  EXPECT_EQ(expand_upce("01234566"), std::nullopt);
  EXPECT_EQ(expand_upce("0123456"), std::nullopt);
}

TEST(BarcodeRetailGs1, ParsesDataBarExpandedForms) {
  const std::vector<Gs1Element> want = {{"01", "98898765432106"}, {"3103", "001750"}, {"10", "12A"}, {"422", "123"}};
  EXPECT_EQ(parse_gs1("(01)98898765432106(3103)001750(10)12A(422)123"), want);
  EXPECT_EQ(parse_gs1("0198898765432106310300175010" "12A\x1d" "422123"), want);
  EXPECT_EQ(find_ai(*parse_gs1("(01)98898765432106(3103)001750"), "01"), "98898765432106");
}

TEST(BarcodeRetailGs1, JoinsWithGroupSeparatorAfterVariableFields) {
  const auto e = parse_gs1("(01)98898765432106(10)12A(422)123(21)123456");
  ASSERT_TRUE(e);
  EXPECT_EQ(join_gs1(*e), "019889876543210610" "12A\x1d" "422123\x1d" "21123456");
}

TEST(BarcodeRetailGs1, RejectsBadGtinAndUnknownAi) {
  EXPECT_EQ(parse_gs1("(01)98898765432107"), std::nullopt);  // wrong check digit
  EXPECT_EQ(parse_gs1("0198898765432107"), std::nullopt);
  EXPECT_EQ(parse_gs1("(05)123"), std::nullopt);              // AI 05 is not assigned
  EXPECT_EQ(parse_gs1("01988987654321"), std::nullopt);       // fixed field too short
}

// tests/fuzz/gs1_fuzz: a GS inside a parenthesised value, or a non-digit in its
// AI, survived, and the joined text then parsed into other elements.
TEST(BarcodeRetailGs1, RejectsControlCharactersInValues) {
  using namespace std::string_literals;
  EXPECT_EQ(parse_gs1("(30)\x1d\0" "17890D(8120)-123"s), std::nullopt);
  EXPECT_EQ(parse_gs1("(10)AB\x1d" "C"), std::nullopt);
  EXPECT_EQ(parse_gs1("11AB\x1d" "CDE"), std::nullopt);  // fixed 6-character date field
  // A space is printable and round-trips: rssexpandedstacked-1/47.png's lot is "1098 1234".
  ASSERT_TRUE(parse_gs1("(10)1098 1234"));
  EXPECT_EQ(parse_gs1("(10)1098 1234")->at(0).value, "1098 1234");
  EXPECT_EQ(parse_gs1("(812])-123"), std::nullopt);  // an AI is digits
  const auto ok = parse_gs1("(10)AB-12/x(30)17");
  ASSERT_TRUE(ok);
  EXPECT_EQ(parse_gs1(join_gs1(*ok)), ok);
}

}  // namespace
}  // namespace checkout::barcode_retail
