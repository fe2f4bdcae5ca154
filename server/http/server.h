#pragma once

/// @file
/// checkoutd's HTTP + WebSocket server (Boost.Beast): the public interface.
///
/// Usage from main:
/// @code
///   boost::asio::io_context ioc;
///   checkout::http::ServerConfig cfg;
///   cfg.endpoint = {boost::asio::ip::make_address("127.0.0.1"), 8080};
///   cfg.tokens = {{"pos-1", "0123456789abcdef", checkout::http::Role::pos}};
///   cfg.web_root = "/path/to/web";
///   checkout::http::Server server(ioc, cfg, backend);   // backend: shared_ptr<ApiBackend>
///   server.start();                                      // throws if it cannot listen
///   boost::asio::signal_set signals(ioc, SIGINT, SIGTERM);
///   signals.async_wait([&](auto, int) { server.stop(); });
///   ioc.run();   // returns once stop() has closed every connection (and nothing else runs)
/// @endcode

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "http/api_backend.h"
#include "http/auth.h"
#include "http/limits.h"

namespace checkout::http {

/// Severity of a log line handed to ServerConfig::log.
enum class LogLevel { debug, info, warning, error };

/// Everything the server is configured with.
struct ServerConfig {
  /// Address to listen on; port 0 picks a free port (see Server::local_endpoint()).
  boost::asio::ip::tcp::endpoint endpoint{boost::asio::ip::make_address("127.0.0.1"), 8080};
  Limits limits;
  /// Bearer tokens. With none, every route that needs a token answers 401.
  std::vector<Token> tokens;
  /// Folder served at "/" (index.html for "/"); empty serves no files.
  std::filesystem::path web_root;
  /// Threads that run request handlers (backend calls may block on SQLite).
  std::size_t handler_threads = 2;
  /// Value of the Server header and of `server` in logs.
  std::string server_name = "checkoutd";
  /// Receives one line per notable event (listen, errors, shutdown). Default:
  /// warnings and errors to stderr.
  std::function<void(LogLevel, const std::string&)> log;
};

/// The HTTP API v1, the WebSocket streams, /metrics, /openapi.json and the web page.
///
/// All I/O runs on the io_context given to the constructor (run it from as many
/// threads as you like: every connection has its own strand). Request handlers
/// run on an internal thread pool, so a slow backend call never stalls I/O.
class Server {
 public:
  /// @pre `backend` is non-null and outlives every request (the server keeps a
  ///   shared reference).
  /// @throws std::invalid_argument for a bad token set or zero limits (the
  ///   message names the field).
  Server(boost::asio::io_context& ioc, ServerConfig config, std::shared_ptr<ApiBackend> backend);

  /// Stops (as stop() would) and waits for handler threads.
  /// @pre the io_context is still alive.
  ~Server();

  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds, listens and starts accepting.
  /// @throws std::system_error naming the endpoint when it cannot bind or listen.
  void start();

  /// The bound endpoint (the real port when configured with port 0).
  /// @pre start() returned.
  boost::asio::ip::tcp::endpoint local_endpoint() const;

  /// Graceful shutdown, callable from any thread, idempotent: stops accepting,
  /// lets in-flight requests finish and their responses go out (with
  /// `Connection: close`), closes idle keep-alive connections and sends
  /// WebSocket close frames (1001 going away); after Limits::shutdown_grace,
  /// closes whatever is still open. The io_context then runs out of server work.
  void stop();

  /// Open connections (HTTP and WebSocket), for tests and health.
  std::size_t open_connections() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace checkout::http
