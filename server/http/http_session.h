#pragma once

/// @file
/// One HTTP/1.1 connection: reads requests (a fresh parser with the body and
/// header limits for each), hands them to the handler pool one at a time, and
/// writes responses from a bounded queue (pipelining). A WebSocket upgrade
/// moves the socket to a WebsocketSession.

#include <array>
#include <deque>
#include <memory>
#include <optional>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "http/server_context.h"

namespace checkout::http {

/// The most a connection's read buffer holds (see HttpSession::buffer_).
std::size_t read_buffer_bytes(const Limits& limits);

class HttpSession : public SessionBase, public std::enable_shared_from_this<HttpSession> {
 public:
  /// @pre `socket` runs on its own strand (the listener accepts onto one).
  HttpSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<ServerContext> ctx);
  ~HttpSession() override;

  /// Registers with the server and starts reading.
  void run();

  void shutdown() override;
  void force_close() override;

 private:
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void refuse(ProblemType type, const std::string& detail, const char* metric);
  void on_response(Response res);
  void queue(Response res);
  void do_write();
  void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
  void start_upgrade(Request req);
  void on_upgrade_decision(Request req, UpgradeDecision decision);
  void do_upgrade(Request req, UpgradeDecision decision);
  void close_when_idle();
  void do_close();
  void do_linger();
  void on_linger(boost::beast::error_code ec, std::size_t bytes);

  boost::beast::tcp_stream stream_;
  // Bounded: the parser's header and body limits do not cover chunk extensions
  // or trailers, which would otherwise grow this buffer without end.
  boost::beast::flat_buffer buffer_;
  std::shared_ptr<ServerContext> ctx_;
  std::optional<beast_http::request_parser<beast_http::string_body>> parser_;
  std::deque<Response> queue_;  // front is being written while writing_
  std::optional<std::pair<Request, UpgradeDecision>> pending_upgrade_;
  bool reading_ = false;
  bool busy_ = false;     // a request is on the handler pool
  bool writing_ = false;
  bool closing_ = false;  // no more requests; close once the queue is written
  bool closed_ = false;
  std::size_t lingered_ = 0;  // bytes read and dropped after our FIN
  std::array<char, 16 * 1024> discard_{};
};

}  // namespace checkout::http
