#include "worker_protocol.h"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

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

bool send_u32(int fd, uint32_t v) { return send_all(fd, &v, sizeof v); }
bool recv_u32(int fd, uint32_t& v, int timeout_ms) { return recv_all(fd, &v, sizeof v, timeout_ms); }

bool send_string(int fd, const std::string& s) {
  return send_u32(fd, static_cast<uint32_t>(s.size())) && send_all(fd, s.data(), s.size());
}
bool recv_string(int fd, std::string& s, int timeout_ms) {
  uint32_t n = 0;
  if (!recv_u32(fd, n, timeout_ms) || n > (1u << 16)) return false;
  s.resize(n);
  return recv_all(fd, s.data(), n, timeout_ms);
}

}  // namespace

bool send_request(int fd, Decoder decoder, bool aligned, const GrayView& image) {
  if (!send_u32(fd, kRequestMagic) || !send_u32(fd, static_cast<uint32_t>(decoder)) || !send_u32(fd, aligned ? 1u : 0u) ||
      !send_u32(fd, static_cast<uint32_t>(image.width)) || !send_u32(fd, static_cast<uint32_t>(image.height)))
    return false;
  for (int y = 0; y < image.height; ++y)
    if (!send_all(fd, image.data + static_cast<size_t>(y) * image.stride, static_cast<size_t>(image.width)))
      return false;
  return true;
}

std::optional<ReceivedRequest> receive_request(int fd) {
  uint32_t magic = 0, decoder = 0, aligned = 0, w = 0, h = 0;
  if (!recv_u32(fd, magic, -1) || magic != kRequestMagic || !recv_u32(fd, decoder, -1) || decoder > 1 ||
      !recv_u32(fd, aligned, -1) || aligned > 1 ||
      !recv_u32(fd, w, -1) || !recv_u32(fd, h, -1) || w == 0 || h == 0 || static_cast<uint64_t>(w) * h > kMaxPixels)
    return std::nullopt;
  ReceivedRequest req;
  req.decoder = static_cast<Decoder>(decoder);
  req.aligned = aligned != 0;
  req.width = static_cast<int>(w);
  req.height = static_cast<int>(h);
  req.pixels.resize(static_cast<size_t>(w) * h);
  if (!recv_all(fd, req.pixels.data(), req.pixels.size(), -1)) return std::nullopt;
  return req;
}

bool send_reply(int fd, const RawReads& reads) {
  if (!send_u32(fd, kReplyMagic) || !send_u32(fd, static_cast<uint32_t>(reads.size()))) return false;
  for (const RawRead& r : reads) {
    float corners[8];
    for (int i = 0; i < 4; ++i) corners[2 * i] = r.corners[i].u, corners[2 * i + 1] = r.corners[i].v;
    if (!send_u32(fd, static_cast<uint32_t>(r.decoder)) || !send_u32(fd, r.gs1 ? 1u : 0u) ||
        !send_string(fd, r.format) || !send_string(fd, r.text) || !send_all(fd, corners, sizeof corners))
      return false;
  }
  return true;
}

std::optional<RawReads> receive_reply(int fd, int timeout_ms) {
  uint32_t magic = 0, n = 0;
  if (!recv_u32(fd, magic, timeout_ms) || magic != kReplyMagic || !recv_u32(fd, n, timeout_ms) || n > 1024)
    return std::nullopt;
  RawReads reads(n);
  for (RawRead& r : reads) {
    uint32_t decoder = 0, gs1 = 0;
    float corners[8];
    if (!recv_u32(fd, decoder, timeout_ms) || decoder > 1 || !recv_u32(fd, gs1, timeout_ms) ||
        !recv_string(fd, r.format, timeout_ms) || !recv_string(fd, r.text, timeout_ms) ||
        !recv_all(fd, corners, sizeof corners, timeout_ms))
      return std::nullopt;
    r.decoder = static_cast<Decoder>(decoder);
    r.gs1 = gs1 != 0;
    for (int i = 0; i < 4; ++i) r.corners[i] = {corners[2 * i], corners[2 * i + 1]};
  }
  return reads;
}

}  // namespace checkout::barcode_retail
