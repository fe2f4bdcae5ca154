#pragma once

// A small synchronous Beast client for tests and benchmarks: HTTP requests,
// raw bytes, and WebSocket streams on loopback.

#include <chrono>
#include <map>
#include <optional>
#include <string>

#include <sys/socket.h>
#include <sys/time.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace checkout::http::testing {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

/// Beast's stream timeouts apply to async operations only: a synchronous read
/// needs the kernel's receive timeout, or a test could block forever.
inline void set_socket_timeout(tcp::socket& s, std::chrono::milliseconds t) {
  timeval tv{static_cast<time_t>(t.count() / 1000), static_cast<suseconds_t>((t.count() % 1000) * 1000)};
  ::setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

/// A received response.
struct Reply {
  unsigned status = 0;
  std::string body;
  bhttp::fields headers;
  bool keep_alive = true;

  nlohmann::json json() const { return nlohmann::json::parse(body); }
  std::string header(bhttp::field f) const { return std::string(headers[f]); }
  std::string header(const char* name) const { return std::string(headers[name]); }
  /// The problem type slug ("lane-busy") of a problem+json body, or "".
  std::string problem() const {
    if (headers[bhttp::field::content_type] != "application/problem+json") return "";
    const std::string type = json().at("type");
    const std::string prefix = "urn:checkoutd:problem:";
    return type.rfind(prefix, 0) == 0 ? type.substr(prefix.size()) : type;
  }
};

/// One keep-alive HTTP connection.
class Client {
 public:
  explicit Client(tcp::endpoint ep, std::chrono::milliseconds timeout = std::chrono::seconds(10))
      : stream_(ioc_), timeout_(timeout), ep_(ep) {
    stream_.connect(ep);
    set_socket_timeout(stream_.socket(), timeout_);
  }

  Reply request(bhttp::verb method, const std::string& target, const std::string& token = "",
                const std::string& body = "", const std::map<std::string, std::string>& headers = {}) {
    bhttp::request<bhttp::string_body> req{method, target, 11};
    req.set(bhttp::field::host, "127.0.0.1");
    if (!token.empty()) req.set(bhttp::field::authorization, "Bearer " + token);
    for (const auto& [k, v] : headers) req.set(k, v);
    if (!body.empty()) {
      if (!headers.count("Content-Type")) req.set(bhttp::field::content_type, "application/json");
      req.body() = body;
    }
    req.prepare_payload();
    bhttp::write(stream_, req);
    return read();
  }

  Reply get(const std::string& target, const std::string& token = "") {
    return request(bhttp::verb::get, target, token);
  }

  /// Sends raw bytes (for malformed requests).
  void send_raw(const std::string& bytes) {
    asio::write(stream_.socket(), asio::buffer(bytes));
  }

  /// Reads one response (throws on EOF / timeout).
  Reply read() {
    bhttp::response_parser<bhttp::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    bhttp::read(stream_, buffer_, parser);
    auto res = parser.release();
    Reply r;
    r.status = res.result_int();
    r.keep_alive = res.keep_alive();
    r.body = std::move(res.body());
    r.headers = std::move(res.base());
    return r;
  }

  /// True once the server has closed the connection (reads EOF).
  bool closed_by_server() {
    beast::error_code ec;
    char c;
    stream_.socket().read_some(asio::buffer(&c, 1), ec);
    return ec == asio::error::eof || ec == asio::error::connection_reset;
  }

  void shutdown() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
  }

  beast::tcp_stream& stream() { return stream_; }

 private:
  asio::io_context ioc_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::chrono::milliseconds timeout_;
  tcp::endpoint ep_;
};

/// A WebSocket stream client.
class WsClient {
 public:
  /// Connects and upgrades; on refusal, `refused` holds the HTTP status.
  WsClient(tcp::endpoint ep, const std::string& target, const std::string& token = "")
      : ws_(ioc_) {
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
    beast::get_lowest_layer(ws_).connect(ep);
    if (!token.empty()) {
      ws_.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
        req.set(bhttp::field::authorization, "Bearer " + token);
      }));
    }
    websocket::response_type res;
    beast::error_code ec;
    // The async form: Beast 1.74's sync handshake leaves `res` empty on refusal.
    ws_.async_handshake(res, "127.0.0.1", target, [&](beast::error_code e) { ec = e; });
    ioc_.run();
    ioc_.restart();
    handshake_status = res.result_int();
    if (ec) {
      refused = true;
      refusal_body = res.body();
      return;
    }
    beast::get_lowest_layer(ws_).expires_never();
    set_socket_timeout(beast::get_lowest_layer(ws_).socket(), std::chrono::seconds(10));
  }

  /// The next message as JSON, or nullopt when the server closed the stream
  /// (close_code then says why) or nothing came within `timeout`.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    beast::flat_buffer buf;
    beast::error_code ec;
    set_socket_timeout(beast::get_lowest_layer(ws_).socket(), timeout);
    ws_.read(buf, ec);
    if (ec) {
      if (ec == websocket::error::closed) close_code = static_cast<int>(ws_.reason().code);
      else error = ec.message();
      return std::nullopt;
    }
    return nlohmann::json::parse(beast::buffers_to_string(buf.data()));
  }

  void close() {
    beast::error_code ec;
    ws_.close(websocket::close_code::normal, ec);
  }

  /// Closes the TCP connection without a close handshake.
  void drop() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  websocket::stream<beast::tcp_stream>& stream() { return ws_; }

  bool refused = false;
  unsigned handshake_status = 0;
  std::string refusal_body;
  int close_code = 0;
  std::string error;

 private:
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
};

}  // namespace checkout::http::testing
