#include "worker_protocol.h"

#include <limits.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

namespace checkout::barcode_retail {
namespace {

bool send_all(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k, n -= static_cast<size_t>(k);
  }
  return true;
}

// timeout_ms < 0 waits forever (the worker side).
bool recv_all(int fd, void* data, size_t n, int timeout_ms) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    if (timeout_ms >= 0) {
      pollfd pfd{fd, POLLIN, 0};
      const int r = ::poll(&pfd, 1, timeout_ms);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
    }
    const ssize_t k = ::recv(fd, p, n, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k, n -= static_cast<size_t>(k);
  }
  return true;
}

// Sends the chunks of `iov` in as few system calls as the kernel allows: one send
// per image row cost a large frame over a thousand calls, a tenth of a simulated
// checkout's CPU on a paravirtualised machine. Consumes `iov`.
bool send_gathered(int fd, std::vector<iovec>& iov) {
  size_t first = 0;
  while (first < iov.size()) {
    msghdr msg{};
    msg.msg_iov = iov.data() + first;
    msg.msg_iovlen = std::min<size_t>(iov.size() - first, IOV_MAX);
    const ssize_t k = ::sendmsg(fd, &msg, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    // Skip what went out: whole chunks, then part of the next.
    size_t sent = static_cast<size_t>(k);
    while (first < iov.size() && sent >= iov[first].iov_len) sent -= iov[first++].iov_len;
    if (sent > 0) {
      iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + sent;
      iov[first].iov_len -= sent;
    }
  }
  return true;
}

bool recv_u32(int fd, uint32_t& v, int timeout_ms) {
  return recv_all(fd, &v, sizeof v, timeout_ms);
}

bool recv_string(int fd, std::string& s, int timeout_ms) {
  uint32_t n = 0;
  if (!recv_u32(fd, n, timeout_ms) || n > (1u << 16)) return false;
  s.resize(n);
  return recv_all(fd, s.data(), n, timeout_ms);
}

}  // namespace

bool send_request(int fd, Decoder decoder, bool aligned, const GrayView& image, int zbar_density) {
  uint32_t header[6] = {kRequestMagic,
                        static_cast<uint32_t>(decoder),
                        aligned ? 1u : 0u,
                        static_cast<uint32_t>(zbar_density),
                        static_cast<uint32_t>(image.width),
                        static_cast<uint32_t>(image.height)};
  std::vector<iovec> iov;
  iov.reserve(static_cast<size_t>(image.height) + 1);
  iov.push_back({header, sizeof header});
  const size_t row = static_cast<size_t>(image.width);
  // Packed rows go as one chunk.
  if (image.stride == image.width)
    iov.push_back({const_cast<uint8_t*>(image.data), row * static_cast<size_t>(image.height)});
  else
    for (int y = 0; y < image.height; ++y)
      iov.push_back(
          {const_cast<uint8_t*>(image.data) + static_cast<size_t>(y) * image.stride, row});
  return send_gathered(fd, iov);
}

std::optional<ReceivedRequest> receive_request(int fd) {
  uint32_t h[6];  // magic, decoder, aligned, zbar density, width, height
  if (!recv_all(fd, h, sizeof h, -1) || h[0] != kRequestMagic || h[1] > 1 || h[2] > 1 ||
      h[3] == 0 || h[3] > kMaxDensity || h[4] == 0 || h[5] == 0 ||
      static_cast<uint64_t>(h[4]) * h[5] > kMaxPixels)
    return std::nullopt;
  ReceivedRequest req;
  req.decoder = static_cast<Decoder>(h[1]);
  req.aligned = h[2] != 0;
  req.zbar_density = static_cast<int>(h[3]);
  req.width = static_cast<int>(h[4]);
  req.height = static_cast<int>(h[5]);
  req.pixels.resize(static_cast<size_t>(h[4]) * h[5]);
  if (!recv_all(fd, req.pixels.data(), req.pixels.size(), -1)) return std::nullopt;
  return req;
}

bool send_reply(int fd, const RawReads& reads) {
  // One send for the whole reply (the host polls and reads it field by field).
  std::string buf;
  auto put = [&](const void* p, size_t n) { buf.append(static_cast<const char*>(p), n); };
  auto put_u32 = [&](uint32_t v) { put(&v, sizeof v); };
  put_u32(kReplyMagic);
  put_u32(static_cast<uint32_t>(reads.size()));
  for (const RawRead& r : reads) {
    float corners[8];
    for (int i = 0; i < 4; ++i)
      corners[2 * i] = r.corners[i].u, corners[2 * i + 1] = r.corners[i].v;
    put_u32(static_cast<uint32_t>(r.decoder));
    put_u32(r.gs1 ? 1u : 0u);
    put_u32(static_cast<uint32_t>(r.format.size()));
    put(r.format.data(), r.format.size());
    put_u32(static_cast<uint32_t>(r.text.size()));
    put(r.text.data(), r.text.size());
    put(corners, sizeof corners);
  }
  return send_all(fd, buf.data(), buf.size());
}

std::optional<RawReads> receive_reply(int fd, int timeout_ms) {
  uint32_t head[2];  // magic, count
  if (!recv_all(fd, head, sizeof head, timeout_ms) || head[0] != kReplyMagic || head[1] > 1024)
    return std::nullopt;
  RawReads reads(head[1]);
  for (RawRead& r : reads) {
    uint32_t kind[2];  // decoder, gs1
    float corners[8];
    if (!recv_all(fd, kind, sizeof kind, timeout_ms) || kind[0] > 1 ||
        !recv_string(fd, r.format, timeout_ms) || !recv_string(fd, r.text, timeout_ms) ||
        !recv_all(fd, corners, sizeof corners, timeout_ms))
      return std::nullopt;
    r.decoder = static_cast<Decoder>(kind[0]);
    r.gs1 = kind[1] != 0;
    for (int i = 0; i < 4; ++i) r.corners[i] = {corners[2 * i], corners[2 * i + 1]};
  }
  return reads;
}

}  // namespace checkout::barcode_retail
