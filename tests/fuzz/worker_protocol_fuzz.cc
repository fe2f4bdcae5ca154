// libFuzzer target: the barcode worker's framing, both directions. Byte 0 picks
// which side reads (the worker reading a request, the host reading a reply);
// the rest arrives on a Unix stream socket whose peer then closes. Malformed
// frames must come back as nullopt, never as a crash or a huge allocation.

#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>

#include "worker_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace checkout::barcode_retail;
  // The whole input must fit in the socket buffer: nothing reads it concurrently.
  if (size < 1 || size > 100000) return 0;
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) __builtin_trap();
  const int buf = 1 << 18;
  ::setsockopt(sv[1], SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  ::setsockopt(sv[0], SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  for (std::size_t off = 1; off < size;) {
    const ssize_t n = ::send(sv[1], data + off, size - off, MSG_NOSIGNAL);
    if (n <= 0) __builtin_trap();
    off += static_cast<std::size_t>(n);
  }
  ::shutdown(sv[1], SHUT_WR);
  if (data[0] & 1) {
    while (auto reads = receive_reply(sv[0], 100)) {
      for (const RawRead& r : *reads) (void)r.text.size();
    }
  } else {
    while (auto req = receive_request(sv[0])) {
      if (req->pixels.size() != static_cast<std::size_t>(req->width) * req->height)
        __builtin_trap();
    }
  }
  ::close(sv[0]);
  ::close(sv[1]);
  return 0;
}
