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

/// Bounds raw ::send / ::recv calls on `s`'s native handle. It does NOT bound
/// Asio's synchronous reads and writes (after EAGAIN they poll without a
/// timeout): use run_with_timeout for those.
inline void set_socket_timeout(tcp::socket& s, std::chrono::milliseconds t) {
  timeval tv{static_cast<time_t>(t.count() / 1000), static_cast<suseconds_t>((t.count() % 1000) * 1000)};
  ::setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

/// Runs one async operation on `ioc` to its end under `stream`'s timeout and
/// returns its error (beast::error::timeout when the time ran out; the stream
/// is closed then). Every read and write here goes through this: a kernel
/// SO_RCVTIMEO does not bound Asio's synchronous reads (after EAGAIN they poll
/// without a timeout), so a test or the kill test could block for ever.
template <class Start>
beast::error_code run_with_timeout(asio::io_context& ioc, beast::tcp_stream& stream,
                                   std::chrono::milliseconds timeout, Start start) {
  beast::error_code ec = asio::error::would_block;
  stream.expires_after(timeout);
  start([&ec](beast::error_code e, std::size_t) { ec = e; });
  ioc.restart();
  ioc.run();
  stream.expires_never();
  return ec;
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
    const beast::error_code ec = run_with_timeout(
        ioc_, stream_, timeout_, [&](auto done) { bhttp::async_write(stream_, req, done); });
    if (ec) throw beast::system_error(ec, "writing " + target);
    return read();
  }

  Reply get(const std::string& target, const std::string& token = "") {
    return request(bhttp::verb::get, target, token);
  }

  /// Sends raw bytes (for malformed requests).
  void send_raw(const std::string& bytes) {
    const beast::error_code ec = run_with_timeout(ioc_, stream_, timeout_, [&](auto done) {
      asio::async_write(stream_, asio::buffer(bytes), done);
    });
    if (ec) throw beast::system_error(ec, "sending raw bytes");
  }

  /// Reads one response (throws on EOF / timeout).
  Reply read() {
    bhttp::response_parser<bhttp::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    const beast::error_code ec = run_with_timeout(ioc_, stream_, timeout_, [&](auto done) {
      bhttp::async_read(stream_, buffer_, parser, done);
    });
    if (ec) throw beast::system_error(ec, "reading a response");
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
    char c;
    const beast::error_code ec = run_with_timeout(ioc_, stream_, timeout_, [&](auto done) {
      stream_.async_read_some(asio::buffer(&c, 1), done);
    });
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
  }

  /// The next message as JSON, or nullopt when the server closed the stream
  /// (close_code then says why) or nothing came within `timeout`.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    beast::flat_buffer buf;
    const beast::error_code ec = run_with_timeout(ioc_, beast::get_lowest_layer(ws_), timeout,
                                                  [&](auto done) { ws_.async_read(buf, done); });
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
