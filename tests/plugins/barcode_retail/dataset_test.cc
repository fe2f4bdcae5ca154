// Done-when criteria of issue 4 on the DEV photos in ../shared/data/barcodes:
// 0 deg over every retail image, rotated (22.5, 45, random) over a sample of
// every fourth image to keep ctest short. The full rotated runs are the CLI's
// job (see plugins/barcode_retail/README.md). Floors are regression guards set
// below the measured scores, not the targets.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "localise.h"
#include "reader.h"
#include "scoring.h"

namespace checkout::barcode_retail {
namespace {

namespace fs = std::filesystem;
const fs::path kData = "../shared/data/barcodes";

struct Sample {
  fs::path image;
  std::string expected;
};

std::vector<Sample> retail_images(int every) {
  std::vector<Sample> out;
  std::vector<fs::path> all;
  for (const auto& e : fs::recursive_directory_iterator(kData)) {
    const auto ext = e.path().extension();
    if ((ext == ".png" || ext == ".jpg") &&
        e.path().parent_path().filename().string().rfind("qrcode", 0) != 0)
      all.push_back(e.path());
  }
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i < all.size(); i += every) {
    fs::path t = all[i];
    t.replace_extension(".txt");
    std::ifstream f(t, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    out.push_back({all[i], ss.str()});
  }
  return out;
}

struct Score {
  int correct = 0, wrong = 0, images = 0, crashes = 0;
};

Score run(Reader& reader, const std::vector<Sample>& samples, double angle, unsigned seed = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(0, 360);
  Score s;
  for (const Sample& x : samples) {
    cv::Mat gray = cv::imread(x.image.string(), cv::IMREAD_GRAYSCALE);
    const double a = seed ? dist(rng) : angle;
    if (a != 0) {
      cv::Matx23d unused;
      gray = rotate_expand(gray, a, unused);
    }
    const ReadResult r = reader.read(gray);
    std::vector<std::string> accepted;
    for (const Symbol& sym : r.symbols)
      if (sym.judged.verdict == CHECKOUT_READ_ACCEPTED) accepted.push_back(sym.judged.read.text);
    const Outcome o = score_image(x.expected, accepted);
    s.images++;
    s.correct += o == Outcome::kCorrect;
    s.wrong += o == Outcome::kWrong;
    s.crashes += r.crashes.crashes;
    if (o == Outcome::kWrong)
      ADD_FAILURE() << "wrong read accepted: " << x.image << " at " << a << " deg";
  }
  return s;
}

class BarcodeRetailDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kData / "manifest.tsv"))
      GTEST_SKIP() << "barcode data missing at " << kData << " (from the repo root)";
    ReaderConfig cfg;
    cfg.worker_path = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
    reader_ = std::make_unique<Reader>(cfg);
  }
  std::unique_ptr<Reader> reader_;
};

TEST_F(BarcodeRetailDataset, AllRetailImagesAtZeroDegrees) {
  const auto samples = retail_images(1);
  ASSERT_EQ(samples.size(), 199u) << "the retail sets hold 199 images";
  const Score s = run(*reader_, samples, 0);
  RecordProperty("correct", s.correct);
  RecordProperty("crashes_contained", s.crashes);
  std::printf("0 deg: %d/%d correct, %d wrong, %d crashes contained\n", s.correct, s.images,
              s.wrong, s.crashes);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_GE(s.correct, 193);  // measured 196 (target 195)
}

TEST_F(BarcodeRetailDataset, RotatedSampleKeepsMostReads) {
  const auto samples = retail_images(4);
  const Score base = run(*reader_, samples, 0);
  for (double angle : {22.5, 45.0, -1.0}) {
    const Score s = angle < 0 ? run(*reader_, samples, 0, 7) : run(*reader_, samples, angle);
    std::printf("%s: %d/%d correct (0 deg: %d), %d wrong, %d crashes contained\n",
                angle < 0 ? "random (seed 7)" : (std::to_string(angle) + " deg").c_str(), s.correct,
                s.images, base.correct, s.wrong, s.crashes);
    EXPECT_EQ(s.wrong, 0);
    EXPECT_GE(s.correct, 0.85 * base.correct);  // measured 0.96-0.97 on all 199 (target 0.95)
  }
}

// A 2 MP frame like the simulated cell's: a DEV photo on a flat backdrop (a
// vertical gradient with sensor noise). The large-frame path (region crops, and
// a whole frame whose flat part zbar skips) reads it as the photo alone, accepted,
// where the photo was pasted. (Here the crop reads it; the whole-frame fallback's
// part is checked by textured_bounds' test and the simulated checkouts.)
TEST_F(BarcodeRetailDataset, ALabelOnTheFlatBackdropOfALargeFrameReadsWhereItIs) {
  const cv::Mat photo = cv::imread((kData / "ean13-1" / "1.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  cv::Mat wall(1200, 1600, CV_32F), noise(1200, 1600, CV_32F), frame;
  for (int v = 0; v < wall.rows; ++v) wall.row(v).setTo(255 * (0.30 + 0.10 * (1.0 - v / 1200.0)));
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, 0, 2.5);
  cv::Mat(wall + noise).convertTo(frame, CV_8U);
  const cv::Rect at(900, 650, photo.cols, photo.rows);
  ASSERT_TRUE((at & cv::Rect(0, 0, frame.cols, frame.rows)) == at);
  photo.copyTo(frame(at));
  const ReadResult alone = reader_->read(photo), large = reader_->read(frame);
  ASSERT_FALSE(alone.symbols.empty());
  ASSERT_FALSE(large.symbols.empty());
  const Symbol& s = large.symbols.front();
  EXPECT_EQ(s.judged.verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_EQ(s.judged.read.text, alone.symbols.front().judged.read.text);
  for (const Point& p : s.corners) {
    EXPECT_GE(p.u, at.x - 2);
    EXPECT_LE(p.u, at.br().x + 2);
    EXPECT_GE(p.v, at.y - 2);
    EXPECT_LE(p.v, at.br().y + 2);
  }
}

// A small label in a large frame: its crop is sampled about 3x finer than the
// photo, so with "zbar_rows": "photo" zbar scans every third row of it (README
// "zbar's scan lines"). The same symbols either way, for fewer of zbar's pixels.
TEST_F(BarcodeRetailDataset, AnUpscaledCropReadsTheSameOnOneZbarLinePerPhotoRow) {
  const cv::Mat photo = cv::imread((kData / "ean13-1" / "1.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  cv::Mat small, frame(1200, 1600, CV_8U, cv::Scalar(90));
  cv::resize(photo, small, cv::Size(), 0.33, 0.33, cv::INTER_AREA);
  small.copyTo(frame(cv::Rect(700, 500, small.cols, small.rows)));
  ReaderConfig every_cfg;
  every_cfg.worker_path = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
  every_cfg.zbar_rows = ZbarRows::kEvery;
  Reader every(every_cfg);
  const ReadResult a = every.read(frame), b = reader_->read(frame);
  ASSERT_FALSE(a.symbols.empty());
  ASSERT_EQ(a.symbols.size(), b.symbols.size());
  for (size_t i = 0; i < a.symbols.size(); ++i) {
    EXPECT_EQ(a.symbols[i].judged.read.text, b.symbols[i].judged.read.text);
    EXPECT_EQ(a.symbols[i].judged.verdict, b.symbols[i].judged.verdict);
  }
  EXPECT_EQ(a.symbols.front().judged.verdict, CHECKOUT_READ_ACCEPTED);
  const auto zbar_mpx = [](const ReadResult& r) {
    const auto j = nlohmann::json::parse(r.report_json)["zbar_mpx"];
    return j["decode"].get<double>() + j["confirm"].get<double>() + j["enhance"].get<double>();
  };
  EXPECT_LT(zbar_mpx(b), 0.6 * zbar_mpx(a)) << b.report_json;
}

// Ten dark stripes (20 bar edges) on a 2 MP frame: the localiser finds them
// bar-like, but no whole symbol has fewer than 34 edges, so by default they get
// no enhancement round ("enhance_min_bar_edges": 30); with the old 12 they did.
TEST_F(BarcodeRetailDataset, StripesWithFewerEdgesThanAnySymbolGetNoEnhancementRound) {
  cv::Mat frame(1200, 1600, CV_8U, cv::Scalar(150));
  for (int k = 0; k < 10; ++k) frame(cv::Rect(700 + 16 * k, 500, 8, 160)).setTo(30);
  ReaderConfig old_cfg;
  old_cfg.worker_path = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
  old_cfg.enhance_min_bar_edges = 12;
  Reader old_gate(old_cfg);
  const auto report = [](const ReadResult& r) { return nlohmann::json::parse(r.report_json); };
  const auto now = report(reader_->read(frame)), before = report(old_gate.read(frame));
  ASSERT_GE(now["candidates"].get<int>(), 1);
  EXPECT_EQ(now["enhance_regions_skipped"], now["enhance_region_edges"].size());
  EXPECT_LT(before["enhance_regions_skipped"].get<int>(), before["enhance_region_edges"].size());
  EXPECT_LT(now["views"].get<int>(), before["views"].get<int>());
}

}  // namespace
}  // namespace checkout::barcode_retail
