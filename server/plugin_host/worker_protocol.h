// The wire between the host and checkout-plugin-worker: one request, one reply,
// each a single SOCK_SEQPACKET message (a fixed header, then the ABI's POD structs
// and strings); pixel data never crosses the socket but lies in a shared memfd
// (SharedArena) that both ends map.
#ifndef CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROTOCOL_H_
#define CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROTOCOL_H_

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "checkout/plugin.h"

namespace checkout::host::wire {

inline constexpr uint32_t kRequestMagic = 0x434B5251;  // "CKRQ"
inline constexpr uint32_t kReplyMagic = 0x434B5250;    // "CKRP"
/// Largest message either end sends or accepts (below the kernel's default
/// socket buffer, so one message always fits).
inline constexpr size_t kMaxMessage = 192 * 1024;
/// Largest number of grasps or barcodes one call may return.
inline constexpr uint32_t kMaxResults = 128;
/// Longest string (last_error, last_report, status_json, scene, config) carried.
inline constexpr size_t kMaxString = 32 * 1024;

/// Worker file descriptors: the socket and the shared arena.
inline constexpr int kSocketFd = 3;
inline constexpr int kArenaFd = 4;

enum class Op : uint32_t {
  create = 1,
  capture_scene,
  execute_grasp,
  lift,
  present,
  place_back,
  drop_in_bag,
  table_empty,
  gripper_signals,
  reset_scene,
  status_json,
  plan,
  read,
  push,            ///< ABI 1.2
  set_grip_force,  ///< ABI 1.4
};

/// The operation's name as in the ABI ("execute_grasp"); "create" for create.
const char* op_name(Op op);

/// What the worker says about a call. ok and plugin_status carry the plugin's own
/// checkout_status; garbage means the plugin's answer could not be sent (e.g. a
/// frame larger than the arena region), which the host treats as a broken worker.
enum class Outcome : uint32_t { ok = 0, plugin_status = 1, garbage = 2 };

struct Header {
  uint32_t magic;
  uint32_t op;       ///< Op
  uint64_t seq;      ///< the reply repeats the request's
  uint32_t outcome;  ///< replies: Outcome
  int32_t status;    ///< replies: the plugin's checkout_status
};

/// A depth frame's or image's place in the arena (offsets from its start).
struct FrameRef {
  uint32_t width, height;
  uint64_t xyz_offset;
  uint64_t intensity_offset;  ///< UINT64_MAX = none
  uint64_t rgb_offset;        ///< UINT64_MAX = none
  checkout_intrinsics intrinsics;
  checkout_pose camera_pose;
  uint64_t stamp_ns;
};

struct ImageRef {
  uint32_t width, height, stride;
  int32_t format;
  uint64_t offset;
};

/// A region of the arena a call may write into (capture_scene, present).
struct Region {
  uint64_t offset, size;
};

inline constexpr uint64_t kNone = UINT64_MAX;

/// Builds a message: header, then appended PODs and length-prefixed strings.
class Writer {
 public:
  Writer(uint32_t magic, Op op, uint64_t seq, Outcome outcome = Outcome::ok, int32_t status = 0);
  template <class T>
  Writer& pod(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof v);
    return *this;
  }
  Writer& bytes(const void* data, size_t size);
  /// Truncated to kMaxString.
  Writer& str(std::string_view s);
  /// Replaces the header's seq (a request is built before its seq is known).
  void set_seq(uint64_t seq) { std::memcpy(buf_.data() + offsetof(Header, seq), &seq, sizeof seq); }
  const std::vector<char>& buffer() const { return buf_; }

 private:
  std::vector<char> buf_;
};

/// Reads a message written by Writer; every read checks the bounds.
class Reader {
 public:
  Reader(const char* data, size_t size) : p_(data), end_(data + size) {}
  /// nullopt when the message is shorter than the header.
  std::optional<Header> header();
  template <class T>
  bool pod(T& v) {
    if (static_cast<size_t>(end_ - p_) < sizeof v) return false;
    std::memcpy(&v, p_, sizeof v);
    p_ += sizeof v;
    return true;
  }
  bool bytes(void* out, size_t size);
  bool str(std::string& out);

 private:
  const char* p_;
  const char* end_;
};

/// Sends one message; false when the peer is gone. Never raises SIGPIPE.
bool send_message(int fd, const std::vector<char>& message);

/// How a receive ended.
enum class Received { message, eof, timeout, error };

/// Receives one message into `out`, waiting at most `timeout_ms` (< 0: for ever).
Received receive_message(int fd, std::vector<char>& out, int timeout_ms);

/// True when `s` is well-formed UTF-8 (no overlongs, no surrogates, <= U+10FFFF).
bool valid_utf8(std::string_view s);

/// The NUL-terminated text in a fixed ABI field; nullopt when it has no NUL.
std::optional<std::string_view> fixed_text(const char* field, size_t size);

}  // namespace checkout::host::wire

#endif  // CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROTOCOL_H_
