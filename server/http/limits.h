#pragma once

/// @file
/// Resource limits of the HTTP server. Defaults are deliberately small: the API
/// carries small JSON bodies, and a lane serves a handful of clients.

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace checkout::http {

/// Every bound the server enforces on a client.
struct Limits {
  /// Largest request body accepted; larger gets 413 and the connection closes.
  std::uint64_t body_bytes = 64 * 1024;
  /// Largest request header block; larger gets 431 and the connection closes.
  std::uint32_t header_bytes = 8 * 1024;
  /// Largest message a WebSocket client may send (clients send nothing but
  /// control frames; anything bigger closes the stream).
  std::size_t websocket_message_bytes = 4 * 1024;
  /// Outbound events queued for one WebSocket client; a client that falls this
  /// far behind is dropped (close code 1013) and may resume with after_seq.
  std::size_t websocket_queue_events = 1024;
  /// Open connections (HTTP and WebSocket); the next one gets 503 and is closed.
  std::size_t max_connections = 256;
  /// Open connections from one client address: one client holding idle sockets
  /// must not take the whole max_connections from the others.
  std::size_t max_connections_per_client = 32;
  /// Deepest nesting of arrays and objects in a JSON request body; deeper gets
  /// 400 before anything else parses, stores or prints it.
  std::size_t json_depth = 32;
  /// Responses queued on one connection (HTTP pipelining) before reading pauses.
  std::size_t pipeline_depth = 8;
  /// A connection must deliver a complete request within this time (covers the
  /// keep-alive wait between requests and slow senders).
  std::chrono::milliseconds idle_timeout{15000};
  /// Writing one response (or one WebSocket message) must finish within this.
  std::chrono::milliseconds write_timeout{10000};
  /// A WebSocket peer silent this long is pinged, then dropped if still silent.
  std::chrono::milliseconds websocket_idle_timeout{30000};
  /// Time Server::stop() gives open connections to finish before closing them.
  std::chrono::milliseconds shutdown_grace{5000};
};

}  // namespace checkout::http
