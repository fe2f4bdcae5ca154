#include "databar_limited.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <numeric>
#include <random>

#include "gtin.h"
#include "normalise.h"

namespace checkout::barcode_retail {
namespace {

std::string random_gtin(std::mt19937& rng) {
  std::uniform_int_distribution<int> digit(0, 9);
  std::string g(1, static_cast<char>('0' + rng() % 2));
  for (int i = 0; i < 12; ++i) g += static_cast<char>('0' + digit(rng));
  return g + gs1_check_digit(g);
}

std::vector<double> runs_from_first_bar(const std::array<int, kLimitedElements>& w, double module) {
  std::vector<double> r;
  for (int i = 1; i < kLimitedElements; ++i) r.push_back(w[i] * module);
  return r;
}

TEST(BarcodeRetailDataBarLimited, EncodesSeventyFourModulesInFortySixElements) {
  std::mt19937 rng(14);
  for (int k = 0; k < 50; ++k) {
    const auto w = encode_databar_limited(random_gtin(rng));
    EXPECT_EQ(std::accumulate(w.begin(), w.end(), 0), kLimitedModules);
    EXPECT_EQ(std::accumulate(w.begin() + 2, w.begin() + 16, 0), 26);
    EXPECT_EQ(std::accumulate(w.begin() + 16, w.begin() + 30, 0), 18);
    EXPECT_EQ(std::accumulate(w.begin() + 30, w.begin() + 44, 0), 26);
  }
  EXPECT_THROW(encode_databar_limited("25012345678907"), std::invalid_argument);  // indicator 2
  EXPECT_THROW(encode_databar_limited("05012345678901"), std::invalid_argument);  // check digit
}

TEST(BarcodeRetailDataBarLimited, DecodesWhatItEncodesAtAnyScaleAndSkew) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (int k = 0; k < 300; ++k) {
    const std::string g = random_gtin(rng);
    std::vector<double> r = runs_from_first_bar(encode_databar_limited(g), 1.7 + 0.01 * k);
    for (double& x : r)
      x *= 1 + jitter(rng) / std::max(1.0, x / 2);  // edge noise of a fraction of a module
    const auto d = decode_databar_limited_runs(r.data());
    ASSERT_TRUE(d.has_value()) << g;
    EXPECT_EQ(*d, g);
  }
}

TEST(BarcodeRetailDataBarLimited, RefusesBrokenWidths) {
  std::mt19937 rng(3);
  int refused = 0, misread = 0;
  for (int k = 0; k < 100; ++k) {
    const std::string g = random_gtin(rng);
    std::vector<double> r = runs_from_first_bar(encode_databar_limited(g), 3);
    // Move one module between two elements of the left character: the
    // checksum (or the character's own structure) no longer holds.
    const int a = 1 + static_cast<int>(rng() % 14),
              b = 1 + (a + 1 + static_cast<int>(rng() % 12)) % 14;
    if (r[a] < 6) continue;
    r[a] -= 3, r[b == 0 ? 1 : b] += 3;
    // Refused, or the module snapped back (the odd/even sum rule) to the
    // original; another GTIN would be a misread the checksum let through.
    const auto d = decode_databar_limited_runs(r.data());
    refused += !d.has_value();
    misread += d.has_value() && *d != g;
  }
  EXPECT_GT(refused, 40);
  EXPECT_LE(misread, 2);
}

TEST(BarcodeRetailDataBarLimited, ReadsRenderedSymbolsBothWaysRound) {
  std::mt19937 rng(21);
  for (int k = 0; k < 10; ++k) {
    const std::string g = random_gtin(rng);
    cv::Mat img = render_databar_limited(g, 3 + k % 3, 40, 6);
    cv::GaussianBlur(img, img, {0, 0}, 0.8);
    cv::Mat f, noise(img.size(), CV_32F);
    img.convertTo(f, CV_32F);
    cv::randn(noise, 0, 6);
    f += noise;
    f.convertTo(img, CV_8U);
    for (int flip = 0; flip < 2; ++flip) {
      cv::Mat view;
      if (flip)
        cv::flip(img, view, 1);
      else
        view = img;
      const RawReads reads = read_databar_limited(view, true);
      ASSERT_EQ(reads.size(), 1u) << g << " at " << 3 + k % 3 << " px/module"
                                  << (flip ? " mirrored" : "");
      EXPECT_EQ(reads[0].text, "01" + g);
      EXPECT_EQ(reads[0].decoder, Decoder::kOwnLimited);
      const auto n = normalise(reads[0]);
      ASSERT_TRUE(n.has_value());
      EXPECT_EQ(n->symbology, "DataBarLimited");
      EXPECT_EQ(n->gtin14, g);
      EXPECT_TRUE(n->check_ok);
      // The outline spans the bars. (At 2 px/module with this blur the decoder
      // loses the symbol: measured, the limit of its edge quantisation.)
      EXPECT_NEAR(reads[0].corners[1].u - reads[0].corners[0].u, 73.0 * (3 + k % 3), 3.0 + k % 3);
    }
  }
}

TEST(BarcodeRetailDataBarLimited, FindsNothingInOtherBars) {
  std::mt19937 rng(5);
  cv::Mat img(60, 400, CV_8UC1, cv::Scalar(220));
  for (int x = 20; x < 380;) {
    const int w = 2 + static_cast<int>(rng() % 8);
    if (rng() % 2) cv::rectangle(img, cv::Rect(x, 10, w, 40), cv::Scalar(30), cv::FILLED);
    x += w;
  }
  EXPECT_TRUE(read_databar_limited(img, false).empty());
}

}  // namespace
}  // namespace checkout::barcode_retail
