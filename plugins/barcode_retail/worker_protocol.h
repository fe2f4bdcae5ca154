#ifndef CHECKOUT_BARCODE_RETAIL_WORKER_PROTOCOL_H_
#define CHECKOUT_BARCODE_RETAIL_WORKER_PROTOCOL_H_

#include <optional>

#include "decoders.h"
#include "raw_read.h"

namespace checkout::barcode_retail {

/// Framing between the host and checkout-barcode-worker over a stream socket.
/// Request: magic, decoder, aligned flag, zbar scan-line density (1..kMaxDensity),
/// width, height, then width*height grey bytes.
/// Reply: magic, count, then per read: decoder, gs1, format, text, 8 floats.
/// All integers are host-endian uint32 (both ends are the same build).
/// Every function returns false / nullopt when the peer is gone or the frame is
/// malformed; none raises SIGPIPE (sends use MSG_NOSIGNAL).
inline constexpr uint32_t kRequestMagic = 0x42524551;  // "BREQ"
inline constexpr uint32_t kReplyMagic = 0x42524550;    // "BREP"
/// Largest image a worker accepts (8 MP covers any camera we drive).
inline constexpr uint32_t kMaxPixels = 8u << 20;
/// Largest zbar scan-line density a request may ask for.
inline constexpr uint32_t kMaxDensity = 16;

/// Sends one decode request (`zbar_density`: zbar scans every n-th line).
/// @pre 1 <= zbar_density <= kMaxDensity.
bool send_request(int fd, Decoder decoder, bool aligned, const GrayView& image,
                  int zbar_density = 1);

/// A request as received by the worker; owns its pixels.
struct ReceivedRequest {
  Decoder decoder = Decoder::kZxing;
  bool aligned = false;
  int zbar_density = 1;
  int width = 0, height = 0;
  std::string pixels;
  GrayView view() const {
    return {reinterpret_cast<const uint8_t*>(pixels.data()), width, height, width};
  }
};

/// Receives one request; nullopt on EOF or a malformed frame.
std::optional<ReceivedRequest> receive_request(int fd);

/// Sends the reads of one request.
bool send_reply(int fd, const RawReads& reads);

/// Receives one reply, waiting at most `timeout_ms` for each chunk; nullopt on
/// EOF (the worker died), timeout or a malformed frame.
std::optional<RawReads> receive_reply(int fd, int timeout_ms);

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_WORKER_PROTOCOL_H_
