#include "normalise.h"

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

RawRead raw(Decoder d, const char* format, const char* text, bool gs1 = false) {
  RawRead r;
  r.decoder = d;
  r.format = format;
  r.text = text;
  r.gs1 = gs1;
  return r;
}

TEST(BarcodeRetailNormalise, UpcAFromBothDecodersIsThirteenDigits) {
  const auto zx = normalise(raw(Decoder::kZxing, "UPC-A", "036602301467"));
  const auto zb = normalise(raw(Decoder::kZbar, "EAN-13", "0036602301467"));
  ASSERT_TRUE(zx && zb);
  EXPECT_EQ(zx->text, "0036602301467");
  EXPECT_EQ(zx->text, zb->text);
  EXPECT_EQ(zx->gtin14, "00036602301467");
  EXPECT_EQ(zx->symbology, "UPC-A");
  EXPECT_EQ(zb->symbology, "UPC-A");
}

TEST(BarcodeRetailNormalise, UpcEIsExpanded) {
  const auto r = normalise(raw(Decoder::kZxing, "UPC-E", "01234565"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->text, "0012345000065");
  EXPECT_EQ(r->gtin14, "00012345000065");
  EXPECT_TRUE(r->check_ok);
}

TEST(BarcodeRetailNormalise, DataBarGetsAi01FromZxing) {
  const auto zx = normalise(raw(Decoder::kZxing, "DataBar", "04412345678909"));
  const auto zb = normalise(raw(Decoder::kZbar, "DataBar", "0104412345678909", true));
  ASSERT_TRUE(zx && zb);
  EXPECT_EQ(zx->text, "0104412345678909");
  EXPECT_EQ(zx->text, zb->text);
  EXPECT_EQ(zx->gtin14, "04412345678909");
}

TEST(BarcodeRetailNormalise, DataBarExpandedFormsAgreeAndYieldGtin) {
  const auto zx = normalise(raw(Decoder::kZxing, "DataBarExpanded", "(01)98898765432106(3103)001750(10)12A(422)123"));
  const auto zb = normalise(raw(Decoder::kZbar, "DataBar-Exp", "0198898765432106310300175010" "12A\x1d" "422123", true));
  ASSERT_TRUE(zx && zb);
  EXPECT_EQ(zx->text, zb->text);
  EXPECT_EQ(zx->text, "0198898765432106310300175010" "12A\x1d" "422123");
  EXPECT_EQ(zx->gtin14, "98898765432106");
}

TEST(BarcodeRetailNormalise, WrongCheckDigitIsFlagged) {
  const auto r = normalise(raw(Decoder::kZbar, "EAN-13", "4006381333932"));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->check_ok);
  EXPECT_EQ(r->gtin14, "");
  const auto d = normalise(raw(Decoder::kZxing, "DataBar", "04412345678908"));
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->check_ok);
}

TEST(BarcodeRetailNormalise, AddOnFromZxingTextAndZbarComponent) {
  const auto zx = normalise(raw(Decoder::kZxing, "EAN-13", "9780735200449 51299"));
  ASSERT_TRUE(zx);
  EXPECT_EQ(zx->text, "978073520044951299");
  EXPECT_EQ(zx->main_text, "9780735200449");
  auto zb = normalise(raw(Decoder::kZbar, "EAN-13", "9780735200449"));
  ASSERT_TRUE(zb);
  EXPECT_TRUE(is_addon_read(raw(Decoder::kZbar, "EAN-5", "51299")));
  attach_addon(*zb, "51299");
  EXPECT_EQ(zb->text, zx->text);
}

TEST(BarcodeRetailNormalise, Itf14IsCheckedPlainItfIsNot) {
  const auto a = normalise(raw(Decoder::kZbar, "I2/5", "00012345678905"));
  const auto b = normalise(raw(Decoder::kZxing, "ITF", "0829220875"));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->symbology, "ITF-14");
  EXPECT_EQ(a->gtin14, "00012345678905");
  EXPECT_EQ(b->symbology, "ITF");
  EXPECT_FALSE(b->has_check);
}

TEST(BarcodeRetailNormalise, Code128Latin1BytesBecomeUtf8) {
  const auto r = normalise(raw(Decoder::kZbar, "CODE-128", "\xf3" "1234"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->text, "\xc3\xb3" "1234");
}

}  // namespace
}  // namespace checkout::barcode_retail
