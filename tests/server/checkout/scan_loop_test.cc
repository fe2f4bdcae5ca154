// The read-ahead of the scan loop on its own: copies that outlive the driver's
// buffer, reads on the other thread, errors brought back to the caller.
#include "checkout/scan_loop.h"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugin_host/plugin_host.h"

namespace checkout::runner {
namespace {

checkout_color_image grey(std::vector<uint8_t>& buf, uint32_t w, uint32_t h, uint32_t stride) {
  return {w, h, stride, CHECKOUT_PIXEL_GRAY8, buf.data()};
}

TEST(OwnedImage, CopiesTheRowsAndDropsTheStride) {
  std::vector<uint8_t> buf(4 * 3, 0xEE);  // 3 rows of 2 pixels in a stride of 4
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 2; ++u) buf[v * 4 + u] = static_cast<uint8_t>(10 * v + u);
  const OwnedImage copy(grey(buf, 2, 3, 4));
  std::fill(buf.begin(), buf.end(), 0);  // the driver's buffer is gone
  const checkout_color_image& img = copy.image();
  EXPECT_EQ(img.width, 2u);
  EXPECT_EQ(img.height, 3u);
  EXPECT_EQ(img.stride, 2u);
  ASSERT_NE(img.data, buf.data());
  EXPECT_EQ(std::vector<uint8_t>(img.data, img.data + 6),
            (std::vector<uint8_t>{0, 1, 10, 11, 20, 21}));
  OwnedImage moved = OwnedImage(grey(buf, 2, 3, 4));
  moved = OwnedImage(copy.image());
  EXPECT_EQ(moved.image().data[5], 21);
}

TEST(OwnedImage, RefusesAnImageItCannotCopy) {
  std::vector<uint8_t> buf(16);
  checkout_color_image bad = grey(buf, 2, 2, 2);
  bad.format = static_cast<checkout_pixel_format>(9);
  EXPECT_THROW(OwnedImage{bad}, std::invalid_argument);
  EXPECT_THROW(OwnedImage(grey(buf, 4, 2, 2)), std::invalid_argument);  // stride < row
  checkout_color_image none = grey(buf, 2, 2, 2);
  none.data = nullptr;
  EXPECT_THROW(OwnedImage{none}, std::invalid_argument);
}

// fake_reader decodes "GTIN:<14 digits>" from row 0 (tests/fakes/fake_scripted_robot.cc).
std::vector<uint8_t> label(const std::string& gtin) {
  std::vector<uint8_t> buf(64 * 8, 0);
  const std::string code = "GTIN:" + gtin;
  std::memcpy(buf.data(), code.data(), code.size());
  return buf;
}

TEST(ReadAhead, ReadsItsCopyWhileTheCallerGoesOn) {
  host::PluginHost host({CHECKOUT_FAKE_PLUGIN_DIR});
  host::BarcodeReader reader(host.load("fake_reader", CHECKOUT_KIND_BARCODE_READER), "{}");
  ReadAhead ahead(reader);
  EXPECT_FALSE(ahead.pending());
  std::vector<uint8_t> buf = label("05012345678900");
  ahead.start(grey(buf, 64, 8, 64), {3, 90, CHECKOUT_PRESENT_FLIPPED});
  EXPECT_TRUE(ahead.pending());
  buf = label("04006381333931");  // the next present overwrites the driver's buffer
  const ReadAhead::Done done = ahead.wait();
  EXPECT_FALSE(ahead.pending());
  EXPECT_EQ(done.place.view, 3);
  EXPECT_EQ(done.place.wrist_deg, 90);
  EXPECT_EQ(done.place.presentation, CHECKOUT_PRESENT_FLIPPED);
  ASSERT_EQ(done.reads.size(), 1u);
  EXPECT_STREQ(done.reads[0].gtin14, "05012345678900");
  // The next read, then one left in flight for the destructor to wait for.
  ahead.start(grey(buf, 64, 8, 64), {4, 120, CHECKOUT_PRESENT_FLIPPED});
  EXPECT_STREQ(ahead.wait().reads.at(0).gtin14, "04006381333931");
  ahead.start(grey(buf, 64, 8, 64), {5, 150, CHECKOUT_PRESENT_FLIPPED});
}

// A reader whose plugin fails on every read (in a test only; the plugin host's
// readers throw the same PluginError).
struct FailingReader : host::BarcodeReaderInterface {
  std::string plugin_name() const override { return "failing_reader"; }
  std::string last_report() const override { return "{}"; }
  bool interrupt(const std::string&) override { return false; }
  std::vector<checkout_barcode> read(const checkout_color_image&) override {
    throw host::PluginError("failing_reader: read failed");
  }
};

TEST(ReadAhead, BringsTheReadersErrorBackToTheCaller) {
  FailingReader reader;
  ReadAhead ahead(reader);
  std::vector<uint8_t> buf = label("05012345678900");
  ahead.start(grey(buf, 64, 8, 64), {0, 0, false});
  EXPECT_THROW(ahead.wait(), host::PluginError);
  EXPECT_FALSE(ahead.pending());
  EXPECT_THROW(ahead.wait(), std::logic_error);  // nothing in flight
  // The thread goes on after an error.
  ahead.start(grey(buf, 64, 8, 64), {1, 30, false});
  EXPECT_THROW(ahead.wait(), host::PluginError);
}

}  // namespace
}  // namespace checkout::runner
