#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reader.h"

namespace checkout::barcode_retail {
namespace {

const std::string kWorker = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
const std::string kFakeWorker = std::string(CHECKOUT_BINARY_DIR) + "/bin/fake_crashing_barcode_worker";
// ZXing-cpp 1.4 (Debian build, asserts on) aborts in Result::operator== on this photo.
const std::string kZxingAbortImage = "../shared/data/barcodes/rss14-1/13.png";

TEST(BarcodeRetailWorkerCrash, ZxingAbortIsContainedAndZbarStillReads) {
  if (!std::filesystem::exists(kZxingAbortImage)) GTEST_SKIP() << "data missing: " << kZxingAbortImage;
  ReaderConfig cfg;
  cfg.worker_path = kWorker;
  cfg.threads = 1;
  Reader reader(cfg);
  const cv::Mat gray = cv::imread(kZxingAbortImage, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(gray.empty());
  const ReadResult r = reader.read(gray);
  if (r.crashes.crashes == 0) GTEST_SKIP() << "this ZXing build did not abort on " << kZxingAbortImage;
  EXPECT_NE(r.crashes.details.at(0).find("zxing: signal 6"), std::string::npos) << r.crashes.details.at(0);
  const auto report = nlohmann::json::parse(r.report_json);
  EXPECT_GE(report.at("crashes_contained").get<int>(), 1);
  EXPECT_GE(report.at("worker_restarts").get<int>(), 1);
  bool zbar_read = false;
  for (const Symbol& s : r.symbols)
    for (const std::string& src : s.sources) zbar_read = zbar_read || (src.rfind("zbar@", 0) == 0 && s.judged.read.gtin14 == "02001234567893");
  EXPECT_TRUE(zbar_read) << "the other decoder must still see the image";
  // The reader keeps working after the crash.
  const ReadResult again = reader.read(cv::imread("../shared/data/barcodes/ean8-1/1.png", cv::IMREAD_GRAYSCALE));
  ASSERT_FALSE(again.symbols.empty());
  EXPECT_EQ(again.symbols[0].judged.read.text, "48512343");
  EXPECT_EQ(again.symbols[0].judged.verdict, CHECKOUT_READ_ACCEPTED);
}

TEST(BarcodeRetailWorkerCrash, SigfpeInEveryRequestIsCountedNotThrown) {
  ReaderConfig cfg;
  cfg.worker_path = kFakeWorker;
  cfg.threads = 2;
  Reader reader(cfg);
  cv::Mat gray(120, 200, CV_8UC1, cv::Scalar(255));
  for (int x = 20; x < 180; x += 6) gray.colRange(x, x + 3).setTo(0);
  const ReadResult r = reader.read(gray);
  EXPECT_TRUE(r.symbols.empty());
  const auto report = nlohmann::json::parse(r.report_json);
  EXPECT_EQ(report.at("crashes_contained").get<int>(), report.at("decodes").get<int>());
  EXPECT_NE(r.crashes.details.at(0).find("signal 8"), std::string::npos) << r.crashes.details.at(0);
}

TEST(BarcodeRetailWorkerCrash, MissingWorkerIsAClearError) {
  ReaderConfig cfg;
  cfg.worker_path = "/nonexistent/checkout-barcode-worker";
  try {
    Reader reader(cfg);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/checkout-barcode-worker"), std::string::npos);
  }
}

}  // namespace
}  // namespace checkout::barcode_retail
