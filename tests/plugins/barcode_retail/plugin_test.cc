#include <dlfcn.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "checkout/plugin.h"

namespace {

const checkout_plugin* load() {
  void* lib = dlopen((std::string(CHECKOUT_PLUGIN_DIR) + "/libbarcode_retail.so").c_str(),
                     RTLD_NOW | RTLD_LOCAL);
  if (!lib) return nullptr;
  auto entry = reinterpret_cast<checkout_plugin_entry_fn>(dlsym(lib, CHECKOUT_ENTRY_SYMBOL));
  return entry ? entry(CHECKOUT_ABI_MAJOR) : nullptr;
}

TEST(BarcodeRetailPlugin, DescriptorAndBadConfig) {
  const checkout_plugin* p = load();
  ASSERT_NE(p, nullptr) << dlerror();
  EXPECT_EQ(p->kind, CHECKOUT_KIND_BARCODE_READER);
  EXPECT_STREQ(p->name, "barcode_retail");
  ASSERT_NE(p->barcode_reader, nullptr);
  char err[256] = {};
  EXPECT_EQ(p->create("{\"mode\": \"spiral\"}", err, sizeof err), nullptr);
  EXPECT_NE(std::string(err).find("mode"), std::string::npos) << err;
  EXPECT_EQ(p->create("{\"catalogue\": [\"4006381333932\"]}", err, sizeof err), nullptr);
  EXPECT_NE(std::string(err).find("4006381333932"), std::string::npos) << err;
  EXPECT_EQ(p->create("{\"itf_lengths\": [10, 7]}", err, sizeof err), nullptr);
  EXPECT_NE(std::string(err).find("itf_lengths entry 7"), std::string::npos) << err;
  EXPECT_EQ(p->create("{\"zbar_rows\": 2}", err, sizeof err), nullptr);
  EXPECT_NE(std::string(err).find("zbar_rows"), std::string::npos) << err;
  EXPECT_EQ(p->create("{\"enhance_min_bar_edges\": -1}", err, sizeof err), nullptr);
  EXPECT_NE(std::string(err).find("enhance_min_bar_edges"), std::string::npos) << err;
}

TEST(BarcodeRetailPlugin, ReadsAnRgbImageThroughTheAbi) {
  const std::string path = "../shared/data/barcodes/upca-1/2.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data missing: " << path;
  const checkout_plugin* p = load();
  ASSERT_NE(p, nullptr);
  char err[256] = {};
  void* self = p->create("{\"threads\": 1}", err, sizeof err);
  ASSERT_NE(self, nullptr) << err;
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR), rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  checkout_color_image img{static_cast<uint32_t>(rgb.cols), static_cast<uint32_t>(rgb.rows),
                           static_cast<uint32_t>(rgb.step), CHECKOUT_PIXEL_RGB8, rgb.data};
  checkout_barcode out[8];
  uint32_t n = 0;
  ASSERT_EQ(p->barcode_reader->read(self, &img, out, 8, &n), CHECKOUT_OK) << p->last_error(self);
  ASSERT_GE(n, 1u);
  EXPECT_STREQ(out[0].text, "0036602301467");
  EXPECT_STREQ(out[0].gtin14, "00036602301467");
  EXPECT_STREQ(out[0].symbology, "UPC-A");
  EXPECT_EQ(out[0].verdict, CHECKOUT_READ_ACCEPTED);
  EXPECT_GE(out[0].confirmations, 2);
  const auto report = nlohmann::json::parse(p->last_report(self));
  EXPECT_TRUE(report.contains("crashes_contained"));
  EXPECT_GT(report.at("timing_ms").at("total").get<double>(), 0.0);

  uint32_t need = 0;
  EXPECT_EQ(p->barcode_reader->read(self, &img, out, 0, &need), CHECKOUT_ERR_CAPACITY);
  EXPECT_EQ(need, n);
  checkout_color_image empty{0, 0, 0, CHECKOUT_PIXEL_GRAY8, nullptr};
  EXPECT_EQ(p->barcode_reader->read(self, &empty, out, 8, &n), CHECKOUT_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(p->last_error(self)).find("empty image"), std::string::npos);
  p->destroy(self);
}

}  // namespace
