#include "acceptance.h"

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

// An observation of `text` (normalised as EAN-13) at a box around (u, v).
Observation ean(const std::string& text, Decoder d, int view, float u = 100, float v = 100) {
  RawRead r;
  r.decoder = d;
  r.format = "EAN-13";
  r.text = text;
  Observation o;
  o.read = *normalise(r);
  o.decoder = d;
  o.view = view;
  o.corners = {Point{u - 50, v - 30}, Point{u + 50, v - 30}, Point{u + 50, v + 30}, Point{u - 50, v + 30}};
  return o;
}

TEST(BarcodeRetailAcceptance, OneReadIsNotEnough) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0)}, {});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_UNCONFIRMED);
  EXPECT_EQ(j[0].confirmations, 1);
}

TEST(BarcodeRetailAcceptance, TwoDecodersOnOneViewConfirm) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0)}, {});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[0].confirmations, 2);
}

TEST(BarcodeRetailAcceptance, OneDecoderOnTwoViewsConfirms) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZbar, 3)}, {});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_ACCEPTED);
}

TEST(BarcodeRetailAcceptance, SameDecoderSameViewTwiceIsOneConfirmation) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 1), ean("4006381333931", Decoder::kZbar, 1)}, {});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  EXPECT_EQ(j.at(0).confirmations, 1);
}

TEST(BarcodeRetailAcceptance, CatalogueGtinNeedsOneRead) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0)}, {"04006381333931"});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_TRUE(j.at(0).in_catalogue);
}

TEST(BarcodeRetailAcceptance, WrongCheckDigitNeverCounts) {
  const auto j = judge({ean("4006381333932", Decoder::kZxing, 0), ean("4006381333932", Decoder::kZbar, 0)},
                       {"04006381333932"});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_BAD_CHECK);
}

TEST(BarcodeRetailAcceptance, OverlappingDisagreementIsConflictOnBothSides) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0),
                        ean("5449000039231", Decoder::kZxing, 1), ean("5449000039231", Decoder::kZbar, 1)},
                       {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_CONFLICT);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, LoneReadIsOutvotedByBothDecodersInManyViews) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0),
                        ean("4006381333931", Decoder::kZbar, 1), ean("5449000039231", Decoder::kZxing, 2)},
                       {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, OneDecoderRepeatingItselfIsOutvotedByBoth) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0),
                        ean("4006381333931", Decoder::kZbar, 1), ean("5449000039231", Decoder::kZbar, 2),
                        ean("5449000039231", Decoder::kZbar, 3)},
                       {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, EqualSingleDecoderReadingsStayInConflict) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZbar, 1),
                        ean("5449000039231", Decoder::kZxing, 0), ean("5449000039231", Decoder::kZxing, 1)},
                       {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_CONFLICT);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, SeparateSymbolsDoNotConflict) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0),
                        ean("5449000039231", Decoder::kZxing, 0, 600, 400), ean("5449000039231", Decoder::kZbar, 0, 600, 400)},
                       {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_ACCEPTED);
}

Observation code128(const std::string& text, Decoder d, int view) {
  RawRead r;
  r.decoder = d;
  r.format = d == Decoder::kZxing ? "Code128" : "CODE-128";
  r.text = text;
  Observation o;
  o.read = *normalise(r);
  o.decoder = d;
  o.view = view;
  o.corners = {Point{0, 0}, Point{100, 0}, Point{100, 40}, Point{0, 40}};
  return o;
}

TEST(BarcodeRetailAcceptance, ZbarWithoutFnc4SupportsZxingLatin1Text) {
  // "\xc3\xb3" is U+00F3; zbar returns 0xF3 - 0x80 = 's'.
  const auto j = judge({code128("\xc3\xb3\xc3\xb3" "12ab", Decoder::kZxing, 0), code128("ss12ab", Decoder::kZbar, 0)}, {});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[0].read.text, "\xc3\xb3\xc3\xb3" "12ab");
  // Any other difference is still a conflict.
  const auto k = judge({code128("\xc3\xb3" "12ab", Decoder::kZxing, 0), code128("t12ab", Decoder::kZbar, 0)}, {});
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[0].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, PlainCode128FromZbarAloneIsNotAccepted) {
  // zbar may have dropped FNC4 shifts: its text alone is not proof of the symbol's.
  const auto zbar_only = judge({code128("ssss1234", Decoder::kZbar, 0), code128("ssss1234", Decoder::kZbar, 1)}, {});
  ASSERT_EQ(zbar_only.size(), 1u);
  EXPECT_EQ(zbar_only[0].confirmations, 2);
  EXPECT_EQ(zbar_only[0].verdict, CHECKOUT_READ_UNCONFIRMED);
  const auto with_zxing = judge({code128("ssss1234", Decoder::kZbar, 0), code128("ssss1234", Decoder::kZxing, 1)}, {});
  EXPECT_EQ(with_zxing.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  const auto zxing_only = judge({code128("ssss1234", Decoder::kZxing, 0), code128("ssss1234", Decoder::kZxing, 1)}, {});
  EXPECT_EQ(zxing_only.at(0).verdict, CHECKOUT_READ_ACCEPTED);
}

TEST(BarcodeRetailAcceptance, AddOnNeedsTwoSources) {
  auto a = ean("9780735200449", Decoder::kZxing, 0);
  auto b = ean("9780735200449", Decoder::kZbar, 0);
  attach_addon(a.read, "51299");
  auto one = judge({a, b}, {});
  EXPECT_EQ(one.at(0).read.text, "9780735200449");
  attach_addon(b.read, "51299");
  auto two = judge({a, b}, {});
  EXPECT_EQ(two.at(0).read.text, "978073520044951299");
}

}  // namespace
}  // namespace checkout::barcode_retail
