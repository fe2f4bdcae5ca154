#include "plugin_host/worker_protocol.h"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <chrono>

namespace checkout::host::wire {

const char* op_name(Op op) {
  switch (op) {
    case Op::create:
      return "create";
    case Op::capture_scene:
      return "capture_scene";
    case Op::execute_grasp:
      return "execute_grasp";
    case Op::lift:
      return "lift";
    case Op::present:
      return "present";
    case Op::place_back:
      return "place_back";
    case Op::drop_in_bag:
      return "drop_in_bag";
    case Op::table_empty:
      return "table_empty";
    case Op::gripper_signals:
      return "gripper_signals";
    case Op::reset_scene:
      return "reset_scene";
    case Op::status_json:
      return "status_json";
    case Op::plan:
      return "plan";
    case Op::read:
      return "read";
    case Op::push:
      return "push";
    case Op::set_grip_force:
      return "set_grip_force";
  }
  return "unknown";
}

Writer::Writer(uint32_t magic, Op op, uint64_t seq, Outcome outcome, int32_t status) {
  pod(Header{magic, static_cast<uint32_t>(op), seq, static_cast<uint32_t>(outcome), status});
}

Writer& Writer::bytes(const void* data, size_t size) {
  const auto* p = static_cast<const char*>(data);
  buf_.insert(buf_.end(), p, p + size);
  return *this;
}

Writer& Writer::str(std::string_view s) {
  if (s.size() > kMaxString) s = s.substr(0, kMaxString);
  pod(static_cast<uint32_t>(s.size()));
  return bytes(s.data(), s.size());
}

std::optional<Header> Reader::header() {
  Header h{};
  if (!pod(h)) return std::nullopt;
  return h;
}

bool Reader::bytes(void* out, size_t size) {
  if (static_cast<size_t>(end_ - p_) < size) return false;
  std::memcpy(out, p_, size);
  p_ += size;
  return true;
}

bool Reader::str(std::string& out) {
  uint32_t n = 0;
  if (!pod(n) || n > kMaxString || static_cast<size_t>(end_ - p_) < n) return false;
  out.assign(p_, n);
  p_ += n;
  return true;
}

bool send_message(int fd, const std::vector<char>& message) {
  if (message.size() > kMaxMessage) return false;
  while (true) {
    const ssize_t n = ::send(fd, message.data(), message.size(), MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(message.size())) return true;
    if (n < 0 && errno == EINTR) continue;
    return false;
  }
}

Received receive_message(int fd, std::vector<char>& out, int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    int wait = -1;
    if (timeout_ms >= 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return Received::timeout;
      wait = static_cast<int>(left);
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, wait);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return Received::error;
    if (r == 0) return Received::timeout;
    out.resize(kMaxMessage + 1);
    const ssize_t n = ::recv(fd, out.data(), out.size(), MSG_TRUNC);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno == ECONNRESET ? Received::eof : Received::error;
    if (n == 0) return Received::eof;
    // A message longer than any we send is a broken peer.
    if (static_cast<size_t>(n) > kMaxMessage) return Received::error;
    out.resize(static_cast<size_t>(n));
    return Received::message;
  }
}

bool valid_utf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    int n = 0;
    uint32_t cp = 0;
    if ((c & 0xE0) == 0xC0)
      n = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0)
      n = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0)
      n = 3, cp = c & 0x07;
    else
      return false;
    for (int k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return false;
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

std::optional<std::string_view> fixed_text(const char* field, size_t size) {
  const void* nul = std::memchr(field, '\0', size);
  if (nul == nullptr) return std::nullopt;
  return std::string_view(field, static_cast<const char*>(nul) - field);
}

}  // namespace checkout::host::wire
