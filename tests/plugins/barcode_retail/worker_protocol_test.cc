#include "worker_protocol.h"

#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace checkout::barcode_retail {
namespace {

struct SocketPair {
  int fd[2] = {-1, -1};
  SocketPair() { EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fd), 0); }
  ~SocketPair() {
    for (int f : fd)
      if (f >= 0) ::close(f);
  }
};

// A request arrives as the view's pixels, rows packed, whatever its stride; a
// frame far larger than the socket's buffer crosses while the worker reads.
void round_trip(int width, int height, int stride) {
  std::vector<uint8_t> buf(static_cast<size_t>(stride) * height);
  for (size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<uint8_t>(i * 2654435761u >> 24);
  const GrayView view{buf.data(), width, height, stride};
  SocketPair s;
  std::optional<ReceivedRequest> got;
  std::thread worker([&] { got = receive_request(s.fd[1]); });
  const bool sent = send_request(s.fd[0], Decoder::kZbar, true, view, 3);
  worker.join();
  ASSERT_TRUE(sent);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->decoder, Decoder::kZbar);
  EXPECT_TRUE(got->aligned);
  EXPECT_EQ(got->zbar_density, 3);
  ASSERT_EQ(got->width, width);
  ASSERT_EQ(got->height, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      ASSERT_EQ(static_cast<uint8_t>(got->pixels[static_cast<size_t>(y) * width + x]),
                buf[static_cast<size_t>(y) * stride + x])
          << "pixel " << x << "," << y;
}

TEST(WorkerProtocol, PackedFrameLargerThanTheSocketBuffer) { round_trip(1600, 1200, 1600); }

TEST(WorkerProtocol, StridedCropOfMoreRowsThanOneSystemCallTakes) { round_trip(300, 2100, 1600); }

TEST(WorkerProtocol, ReplyRoundTrip) {
  RawReads reads(2);
  reads[0].decoder = Decoder::kZxing;
  reads[0].format = "EAN-13";
  reads[0].text = "4006381333931";
  reads[0].corners[2] = {12.5f, 7.25f};
  reads[1].decoder = Decoder::kZbar;
  reads[1].gs1 = true;
  reads[1].format = "DataBar";
  reads[1].text = "0100012345678905";
  SocketPair s;
  ASSERT_TRUE(send_reply(s.fd[1], reads));
  const auto got = receive_reply(s.fd[0], 1000);
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(got->size(), 2u);
  EXPECT_EQ((*got)[0].text, "4006381333931");
  EXPECT_EQ((*got)[0].corners[2].u, 12.5f);
  EXPECT_EQ((*got)[0].corners[2].v, 7.25f);
  EXPECT_EQ((*got)[1].decoder, Decoder::kZbar);
  EXPECT_TRUE((*got)[1].gs1);
  EXPECT_EQ((*got)[1].format, "DataBar");
}

TEST(WorkerProtocol, MalformedRequestIsRefused) {
  // magic, decoder, aligned, zbar density, width, height
  const uint32_t bad[][6] = {{kRequestMagic, 7, 0, 1, 10, 10},                 // no decoder 7
                             {kRequestMagic, 1, 0, 0, 10, 10},                 // density 0
                             {kRequestMagic, 1, 0, kMaxDensity + 1, 10, 10}};  // too sparse
  for (const auto& b : bad) {
    SocketPair s;
    ASSERT_EQ(::send(s.fd[0], b, sizeof b, 0), static_cast<ssize_t>(sizeof b));
    EXPECT_FALSE(receive_request(s.fd[1]).has_value())
        << "decoder " << b[1] << ", density " << b[3];
  }
}

TEST(WorkerProtocol, SilentWorkerTimesOut) {
  SocketPair s;
  EXPECT_FALSE(receive_reply(s.fd[0], 50).has_value());
}

}  // namespace
}  // namespace checkout::barcode_retail
