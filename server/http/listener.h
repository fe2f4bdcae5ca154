#pragma once

/// @file
/// Accepts TCP connections and hands each to an HttpSession on its own strand.

#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include "http/server_context.h"

namespace checkout::http {

/// The accept loop. Over Limits::max_connections a connection gets a canned 503
/// problem and is closed, so a flood cannot exhaust file descriptors or memory.
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Opens, binds and listens.
  /// @throws std::system_error naming the endpoint.
  Listener(std::shared_ptr<ServerContext> ctx, boost::asio::ip::tcp::endpoint endpoint);

  /// Starts accepting (returns at once).
  void run();

  /// Stops accepting; any thread.
  void stop();

  boost::asio::ip::tcp::endpoint local_endpoint() const { return endpoint_; }

 private:
  void do_accept();
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);
  void reject(boost::asio::ip::tcp::socket socket, const std::string& why);

  std::shared_ptr<ServerContext> ctx_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;
  boost::asio::ip::tcp::endpoint endpoint_;
};

}  // namespace checkout::http
