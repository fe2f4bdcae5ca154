// A seeded sample of the wrong-read torture set (torture.h) from two DEV photos:
// nothing but the right text may be accepted. The whole set is the job of
// checkout-barcode-torture (see plugins/barcode_retail/README.md).
#include "torture.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "reader.h"

namespace checkout::barcode_retail {
namespace {

namespace fs = std::filesystem;
const fs::path kData = "../shared/data/barcodes";

class BarcodeRetailTorture : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData / "manifest.tsv"))
      GTEST_SKIP() << "barcode data missing at " << kData << " (from the repo root)";
    ReaderConfig cfg;
    cfg.worker_path = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
    reader_ = std::make_unique<Reader>(cfg);
  }

  TortureSource source(const std::string& rel) {
    TortureSource s;
    s.name = rel;
    s.gray = cv::imread((kData / rel).string(), cv::IMREAD_GRAYSCALE);
    std::ifstream f(fs::path(kData / rel).replace_extension(".txt"), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    s.expected = ss.str();
    for (const Symbol& sym : reader_->read(s.gray).symbols)
      if (sym.judged.verdict == CHECKOUT_READ_ACCEPTED && sym.judged.read.text == s.expected)
        s.symbol = sym.region;
    return s;
  }

  std::unique_ptr<Reader> reader_;
};

TEST(BarcodeRetailTortureScore, ScoredLikeTheDevPhotos) {
  const std::string upc_addon = "007183100799512";  // UPC-A as EAN-13 + its 2-digit add-on
  const std::string upc = "0071831007995";
  EXPECT_EQ(score_torture_case(upc_addon, upc_addon, {upc_addon}), TortureOutcome::kCorrect);
  // The right GTIN with its add-on hidden: not a wrong item.
  EXPECT_EQ(score_torture_case(upc_addon, upc_addon, {upc}), TortureOutcome::kAddonMissing);
  EXPECT_EQ(score_torture_case("", upc_addon, {upc}), TortureOutcome::kHiddenRight);
  EXPECT_EQ(score_torture_case("", upc, {upc}), TortureOutcome::kHiddenRight);
  EXPECT_EQ(score_torture_case("", upc, {}), TortureOutcome::kNothing);
  EXPECT_EQ(score_torture_case(upc, upc, {}), TortureOutcome::kNothing);
  // Another number, also beside the right one, is wrong.
  EXPECT_EQ(score_torture_case("", "8480000823274", {"8480000823236"}), TortureOutcome::kWrong);
  EXPECT_EQ(score_torture_case(upc, upc, {upc, "8480000823236"}), TortureOutcome::kWrong);
  EXPECT_EQ(score_torture_case("", "0829220875", {"220875"}), TortureOutcome::kWrong);
  EXPECT_STREQ(torture_outcome_name(TortureOutcome::kAddonMissing), "addon-missing");
}

TEST_F(BarcodeRetailTorture, CasesAreLabelledAndCoverEveryKind) {
  const TortureSource s = source("upca-1/12.png");
  ASSERT_GT(s.symbol.size.width, 0) << "the reader no longer reads upca-1/12.png";
  std::mt19937 rng(14);
  const auto cases = make_torture_cases(s, rng);
  ASSERT_EQ(cases.size(), 18u);
  int must_not = 0;
  for (const TortureCase& c : cases) {
    EXPECT_FALSE(c.image.empty()) << c.name;
    must_not += c.expect.empty();
    if (c.kind.rfind("cut", 0) == 0 || c.kind.rfind("finger-full", 0) == 0) {
      EXPECT_TRUE(c.expect.empty()) << c.kind;
    } else {
      EXPECT_EQ(c.expect, s.expected) << c.kind;
    }
  }
  EXPECT_EQ(must_not, 12);
}

// The full set's misreads before the deconvolution and plain-ITF rules (seed 1,
// checkout-barcode-torture's cases): ean13-1/3.png with its last ~10 % painted
// over read 8480000823236 by ZXing in deconvolved views; a cut ITF-10 read as
// the plain ITF 220875 and a finger across an ITF-14 as 30712345, both decoders.
TEST_F(BarcodeRetailTorture, FormerMisreadsOfTheFullSetAreNotAccepted) {
  const std::vector<std::pair<std::string, std::string>> former = {
      {"ean13-1/3.png", "cut-right-90"},
      {"itf-1/13.png", "cut-left-70"},
      {"itf-1/1.png", "finger-full-1"}};
  for (const auto& [rel, kind] : former) {
    TortureSource s = source(rel);
    ASSERT_GT(s.symbol.size.width, 0) << "the reader no longer reads " << rel;
    s.name = fs::path(rel).parent_path().string() + "_" + fs::path(rel).stem().string();
    std::mt19937 rng(torture_case_seed(1, s.name));
    bool found = false;
    for (const TortureCase& c : make_torture_cases(s, rng)) {
      if (c.kind != kind) continue;
      found = true;
      ASSERT_TRUE(c.expect.empty()) << c.name;
      std::vector<std::string> accepted;
      for (const Symbol& sym : reader_->read(c.image).symbols)
        if (sym.judged.verdict == CHECKOUT_READ_ACCEPTED) accepted.push_back(sym.judged.read.text);
      EXPECT_NE(score_torture_case(c.expect, s.expected, accepted), TortureOutcome::kWrong)
          << c.name << ": accepted " << (accepted.empty() ? "" : accepted.front());
    }
    EXPECT_TRUE(found) << rel << " " << kind;
  }
}

TEST_F(BarcodeRetailTorture, SeededSampleAcceptsNothingWrong) {
  std::vector<TortureCase> pool;
  for (const char* rel : {"upca-1/12.png", "ean13-1/1.png"}) {
    const TortureSource s = source(rel);
    ASSERT_GT(s.symbol.size.width, 0) << "the reader no longer reads " << rel;
    std::mt19937 rng(14);
    for (TortureCase& c : make_torture_cases(s, rng)) pool.push_back(std::move(c));
  }
  std::mt19937 pick(2026);
  std::shuffle(pool.begin(), pool.end(), pick);
  pool.resize(10);
  int right = 0, readable = 0;
  for (const TortureCase& c : pool) {
    readable += !c.expect.empty();
    for (const Symbol& sym : reader_->read(c.image).symbols) {
      if (sym.judged.verdict != CHECKOUT_READ_ACCEPTED) continue;
      if (!c.expect.empty() && sym.judged.read.text == c.expect)
        ++right;
      else if (!c.expect.empty())
        ADD_FAILURE() << c.name << ": accepted " << sym.judged.read.text << ", expected "
                      << c.expect;
      else
        ADD_FAILURE() << c.name << " must not be accepted; accepted " << sym.judged.read.text;
    }
  }
  RecordProperty("readable", readable);
  RecordProperty("readable_accepted", right);
  std::printf("torture sample: %d of %d readable cases accepted right\n", right, readable);
}

}  // namespace
}  // namespace checkout::barcode_retail
