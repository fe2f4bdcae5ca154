#include "checkout/scan_evidence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "checkout/plugin.h"

namespace checkout::runner {
namespace {

using ::testing::HasSubstr;

const std::string kSoap = "05012345678900";     // in the catalogue
const std::string kPills = "04006381333931";    // in the catalogue
const std::string kUnknown = "00012345678905";  // not in the catalogue
const std::string kUpcE = "00012345000065";     // in the catalogue, read as UPC-E

ScanEvidence make(int confirm_views = 4) {
  const std::set<std::string> cat{kSoap, kPills, kUpcE};
  return ScanEvidence([cat](const std::string& g) { return cat.count(g) > 0; },
                      ScanRules{confirm_views});
}

ViewRead accepted(const std::string& g, int confirmations, const std::string& sym = "EAN-13") {
  return {g, sym, CHECKOUT_READ_ACCEPTED, confirmations};
}
ViewRead unconfirmed(const std::string& g, const std::string& sym = "EAN-13") {
  return {g, sym, CHECKOUT_READ_UNCONFIRMED, 1};
}

TEST(ScanEvidence, BothDecodersInOneFrameChargeAKnownProduct) {
  ScanEvidence e = make();
  const ScanDecision d = e.add_view({accepted(kSoap, 2)});
  EXPECT_EQ(d.action, ScanAction::kCharge);
  EXPECT_EQ(d.gtin14, kSoap);
  EXPECT_EQ(d.view, 0);
}

TEST(ScanEvidence, OneDecoderInOneFrameIsNotEnough) {
  ScanEvidence e = make();
  EXPECT_EQ(e.add_view({accepted(kSoap, 1)}).action, ScanAction::kLookAgain);
  EXPECT_EQ(e.add_view({}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({accepted(kSoap, 1)});
  EXPECT_EQ(d.action, ScanAction::kCharge);
  EXPECT_EQ(d.gtin14, kSoap);
}

TEST(ScanEvidence, AOneFrameMisreadIsNotChargedAndDoesNotBlockTheRightRead) {
  ScanEvidence e = make();
  // Frame 0: one decoder, several crops of the frame, a wrong catalogue GTIN.
  EXPECT_EQ(e.add_view({accepted(kPills, 1)}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({accepted(kSoap, 2)});
  EXPECT_EQ(d.action, ScanAction::kCharge);
  EXPECT_EQ(d.gtin14, kSoap);
}

TEST(ScanEvidence, WeakSymbologiesNeedASecondFrame) {
  ScanEvidence e = make();
  EXPECT_EQ(e.add_view({accepted(kUpcE, 2, "UPC-E")}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({accepted(kUpcE, 1, "UPC-E")});
  EXPECT_EQ(d.action, ScanAction::kCharge);
  EXPECT_EQ(d.view, 0);  // the frame with most evidence is recorded
  EXPECT_TRUE(is_weak_symbology("DataBarLimited"));
  EXPECT_TRUE(is_weak_symbology("ITF"));
  EXPECT_FALSE(is_weak_symbology("EAN-13"));
}

TEST(ScanEvidence, ConflictsAndBadChecksAreNoEvidence) {
  ScanEvidence e = make();
  e.add_view({{kSoap, "EAN-13", CHECKOUT_READ_CONFLICT, 2}});
  EXPECT_EQ(e.add_view({{kSoap, "EAN-13", CHECKOUT_READ_BAD_CHECK, 2}}).action,
            ScanAction::kLookAgain);
  EXPECT_EQ(e.finish().action, ScanAction::kNotFound);
  EXPECT_EQ(e.finish().reason, "no barcode read");
}

TEST(ScanEvidence, TwoUnconfirmedFramesChargeOnlyAKnownStrongSymbol) {
  ScanEvidence known = make();
  known.add_view({unconfirmed(kSoap)});
  EXPECT_EQ(known.add_view({unconfirmed(kSoap)}).action, ScanAction::kCharge);
  ScanEvidence weak = make();
  weak.add_view({unconfirmed(kUpcE, "UPC-E")});
  EXPECT_EQ(weak.add_view({unconfirmed(kUpcE, "UPC-E")}).action, ScanAction::kLookAgain);
}

TEST(ScanEvidence, ConflictingViewsNeedAPersonNeverAChoice) {
  ScanEvidence e = make();
  EXPECT_EQ(e.add_view({accepted(kUnknown, 2)}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({accepted(kSoap, 2)});
  EXPECT_EQ(d.action, ScanAction::kNeedsAttention);
  EXPECT_THAT(d.reason, HasSubstr("conflicting"));
  EXPECT_THAT(d.reason, HasSubstr(kSoap));
  EXPECT_THAT(d.reason, HasSubstr(kUnknown));
}

TEST(ScanEvidence, TwoReadingsInOneFrameAlsoConflict) {
  ScanEvidence e = make();
  EXPECT_EQ(e.add_view({accepted(kSoap, 2), accepted(kPills, 2)}).action,
            ScanAction::kNeedsAttention);
}

TEST(ScanEvidence, AnUnknownGtinIsChargedOnceASecondViewConfirmsIt) {
  ScanEvidence e = make();
  EXPECT_EQ(e.add_view({accepted(kUnknown, 2)}).action, ScanAction::kLookAgain);
  EXPECT_EQ(e.add_view({}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({unconfirmed(kUnknown)});
  EXPECT_EQ(d.action, ScanAction::kCharge);
  EXPECT_EQ(d.gtin14, kUnknown);
}

TEST(ScanEvidence, AnUnconfirmedUnknownGtinIsAnUnknownItemAfterTheBound) {
  ScanEvidence e = make(2);
  EXPECT_EQ(e.add_view({accepted(kUnknown, 2)}).action, ScanAction::kLookAgain);
  EXPECT_EQ(e.add_view({}).action, ScanAction::kLookAgain);
  const ScanDecision d = e.add_view({});
  EXPECT_EQ(d.action, ScanAction::kNeedsAttention);
  EXPECT_THAT(d.reason, HasSubstr("unknown item"));
  EXPECT_EQ(d.gtin14, kUnknown);
}

TEST(ScanEvidence, AKnownGtinSeenOnceIsNotFoundWhenTheViewsRunOut) {
  ScanEvidence e = make();
  e.add_view({accepted(kSoap, 1)});
  e.add_view({unconfirmed(kUnknown)});  // a stray single read of something else
  const ScanDecision d = e.finish();
  EXPECT_EQ(d.action, ScanAction::kNotFound);
  EXPECT_THAT(d.reason, HasSubstr("one view only"));
}

TEST(ScanEvidence, ALoneSightingIsTheFrameOfAKnownReadingNoOtherFrameSaw) {
  ScanEvidence e = make();
  EXPECT_EQ(e.lone_sighting(), -1);
  e.add_view({});
  e.add_view({accepted(kSoap, 1)});
  e.add_view({unconfirmed(kUnknown)});  // a stray unconfirmed read is nothing
  EXPECT_EQ(e.lone_sighting(), 1);
  e.add_view({accepted(kSoap, 1)});  // confirmed: charged, nothing lone
  EXPECT_EQ(e.lone_sighting(), -1);
}

TEST(ScanEvidence, NoLoneSightingWhenTwoDecodersReadAnUnknownGtin) {
  ScanEvidence e = make();
  e.add_view({accepted(kSoap, 1)});
  e.add_view({accepted(kUnknown, 2)});  // needs a person whatever comes next
  EXPECT_EQ(e.lone_sighting(), -1);
}

// One decoder's read of a code not in the catalogue, in one frame, is a misread
// until another view agrees: the item is scanned on, not set aside for a person.
TEST(ScanEvidence, OneDecodersUnknownGtinInOneFrameIsALoneSightingNotAnUnknownItem) {
  ScanEvidence e = make(2);
  e.add_view({});
  EXPECT_EQ(e.add_view({accepted(kUnknown, 1)}).action, ScanAction::kLookAgain);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(e.add_view({}).action, ScanAction::kLookAgain);
  EXPECT_EQ(e.lone_sighting(), 1);
  const ScanDecision d = e.finish();
  EXPECT_EQ(d.action, ScanAction::kNotFound);
  EXPECT_THAT(d.reason, HasSubstr("one view only"));
  EXPECT_THAT(d.reason, HasSubstr(kUnknown));
}

TEST(ScanEvidence, RefusesAMissingCatalogue) {
  EXPECT_THROW(ScanEvidence(nullptr), std::invalid_argument);
  EXPECT_THROW(ScanEvidence([](const std::string&) { return true; }, ScanRules{0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace checkout::runner
