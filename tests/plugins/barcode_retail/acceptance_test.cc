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

TEST(BarcodeRetailAcceptance, OneDecoderOnTwoViewsIsOnePieceOfEvidence) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZbar, 3)}, {});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j.at(0).confirmations, 1);
  EXPECT_EQ(j.at(0).views, 2);
}

TEST(BarcodeRetailAcceptance, InTheSweepZbarAloneNeverAccepts) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZbar, 3),
                        ean("4006381333931", Decoder::kZbar, 5)},
                       {}, OneDecoder::kZxingOnly);
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  const auto both = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZxing, 3)}, {},
                          OneDecoder::kNone);
  EXPECT_EQ(both.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  // ZXing's repeats may accept in the sweep (its outline is the one the partial test can check).
  const auto zxing = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZxing, 3)}, {},
                           OneDecoder::kZxingOnly);
  EXPECT_EQ(zxing.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(zxing.at(0).confirmations, 1);
  EXPECT_EQ(judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZxing, 3)}, {},
                  OneDecoder::kNone)
                .at(0)
                .verdict,
            CHECKOUT_READ_UNCONFIRMED);
}

TEST(BarcodeRetailAcceptance, SameDecoderSameViewTwiceIsOneConfirmation) {
  const auto j = judge({ean("4006381333931", Decoder::kZbar, 1), ean("4006381333931", Decoder::kZbar, 1)}, {});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  EXPECT_EQ(j.at(0).confirmations, 1);
}

TEST(BarcodeRetailAcceptance, TheCatalogueLowersNoBar) {
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0)}, {"04006381333931"});
  EXPECT_EQ(j.at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  EXPECT_TRUE(j.at(0).in_catalogue);
}

Observation upce(const std::string& text8, Decoder d, int view, float u = 100, float half = 27) {
  RawRead r;
  r.decoder = d;
  r.format = d == Decoder::kZxing ? "UPC-E" : "UPC-E";
  r.text = text8;
  Observation o;
  o.read = *normalise(r);
  o.decoder = d;
  o.view = view;
  o.corners = {Point{u - half, 70}, Point{u + half, 70}, Point{u + half, 130}, Point{u - half, 130}};
  return o;
}

TEST(BarcodeRetailAcceptance, WeakSymbologiesNeedBothDecoders) {
  // The wrong read: zbar alone, the full frame and a padded copy.
  const auto one = judge({upce("01234565", Decoder::kZbar, 0), upce("01234565", Decoder::kZbar, 1)}, {});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].read.symbology, "UPC-E");
  EXPECT_EQ(one[0].verdict, CHECKOUT_READ_UNCONFIRMED);
  const auto both = judge({upce("01234565", Decoder::kZbar, 0), upce("01234565", Decoder::kZxing, 1)}, {});
  EXPECT_EQ(both.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(both.at(0).confirmations, 2);
}

Observation itf(const std::string& text, Decoder d, int view) {
  RawRead r;
  r.decoder = d;
  r.format = d == Decoder::kZxing ? "ITF" : "I2/5";
  r.text = text;
  Observation o;
  o.read = *normalise(r);
  o.decoder = d;
  o.view = view;
  o.corners = {Point{50, 70}, Point{150, 70}, Point{150, 130}, Point{50, 130}};
  return o;
}

TEST(BarcodeRetailAcceptance, ReadsOnlyInDeconvolvedViewsNeedBothDecoders) {
  // ean13-1/3.png with its end painted over: ZXing read 8480000823236 in two
  // deconvolved views only (the filter's ringing beside the paint's edge).
  auto a = ean("8480000823236", Decoder::kZxing, 4), b = ean("8480000823236", Decoder::kZxing, 7);
  a.deconvolved = b.deconvolved = true;
  EXPECT_EQ(judge({a, b}, {}).at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  // The same pixels read without the filter count as before ...
  auto c = b;
  c.deconvolved = false;
  EXPECT_EQ(judge({a, c}, {}).at(0).verdict, CHECKOUT_READ_ACCEPTED);
  // ... and both decoders in deconvolved views are two pieces (rss14-1/15.png).
  auto z = ean("8480000823236", Decoder::kZbar, 7);
  z.deconvolved = true;
  const auto both = judge({a, z}, {});
  EXPECT_EQ(both.at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(both.at(0).confirmations, 2);
}

TEST(BarcodeRetailAcceptance, PlainItfOnlyAtTheLengthsInUse) {
  // A short scan of a cut ITF-10 (torture set: itf-1/13.png, 70 % visible).
  const std::vector<Observation> short_scan = {itf("220875", Decoder::kZxing, 0), itf("220875", Decoder::kZbar, 0)};
  EXPECT_EQ(judge(short_scan, {}).at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  EXPECT_EQ(judge(short_scan, {}, OneDecoder::kAny, {6, 10}).at(0).verdict, CHECKOUT_READ_ACCEPTED);
  const std::vector<Observation> whole = {itf("0829220875", Decoder::kZxing, 0), itf("0829220875", Decoder::kZbar, 0)};
  EXPECT_EQ(judge(whole, {}).at(0).verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(judge(whole, {}, OneDecoder::kAny, {}).at(0).verdict, CHECKOUT_READ_UNCONFIRMED);
  // ITF-14 has a check digit and is not a plain ITF: the lengths do not apply.
  const std::vector<Observation> itf14 = {itf("00012345678905", Decoder::kZxing, 0),
                                          itf("00012345678905", Decoder::kZbar, 0)};
  EXPECT_EQ(judge(itf14, {}, OneDecoder::kAny, {}).at(0).read.symbology, "ITF-14");
  EXPECT_EQ(judge(itf14, {}, OneDecoder::kAny, {}).at(0).verdict, CHECKOUT_READ_ACCEPTED);
}

TEST(BarcodeRetailAcceptance, APartialReadIsRejectedWhateverItsCheckDigit) {
  auto a = ean("4006381333931", Decoder::kZxing, 0), b = ean("4006381333931", Decoder::kZbar, 0);
  b.partial = true;
  const auto j = judge({a, b}, {});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_TRUE(j[0].partial);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, APartialReadVetoesOnlyASingleDecoderReading) {
  auto p = upce("01234565", Decoder::kZbar, 0);
  p.partial = true;
  const auto j = judge({ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 1), p}, {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
  const auto k = judge({ean("4006381333931", Decoder::kZbar, 0), ean("4006381333931", Decoder::kZbar, 1), p}, {});
  EXPECT_EQ(k.at(0).verdict, CHECKOUT_READ_CONFLICT);
}

TEST(BarcodeRetailAcceptance, AReadInsideALongerSymbolIsRejected) {
  // A UPC-E (half as long) inside an EAN-13's outline, both decoders on each.
  const std::vector<Observation> in = {ean("4006381333931", Decoder::kZxing, 0), ean("4006381333931", Decoder::kZbar, 0),
                                       upce("01234565", Decoder::kZbar, 0), upce("01234565", Decoder::kZxing, 1)};
  const auto j = judge(in, {});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(j[1].verdict, CHECKOUT_READ_CONFLICT);
  EXPECT_TRUE(j[1].nested);
  // With one decoder behind the longer reading, neither is accepted.
  const auto k = judge({in[0], in[2], in[3]}, {});
  EXPECT_EQ(k.at(0).verdict, CHECKOUT_READ_CONFLICT);
  EXPECT_EQ(k.at(1).verdict, CHECKOUT_READ_CONFLICT);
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
  EXPECT_EQ(zbar_only[0].views, 2);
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
