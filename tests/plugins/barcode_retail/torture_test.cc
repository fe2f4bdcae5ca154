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
