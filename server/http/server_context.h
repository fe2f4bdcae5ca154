#pragma once

/// @file
/// State shared by the listener and every session (internal to checkout_http).

#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/thread_pool.hpp>

#include "http/api_backend.h"
#include "http/auth.h"
#include "http/metrics.h"
#include "http/problem.h"
#include "http/router.h"
#include "http/server.h"
#include "http/static_files.h"

namespace checkout::http {

/// A connection the server can ask to close.
class SessionBase {
 public:
  virtual ~SessionBase() = default;
  /// Finish what is in flight, then close. Any thread.
  virtual void shutdown() = 0;
  /// Close the socket now. Any thread.
  virtual void force_close() = 0;
};

/// Where a WebSocket upgrade request goes, decided on a handler thread.
struct UpgradeDecision {
  std::optional<Response> refusal;  ///< set: answer this and close
  StreamTopic topic;
  /// The checkout to replay first: the topic's checkout, or a lane's active one.
  std::string initial_checkout;
  /// Replay starts after this seq of initial_checkout.
  std::int64_t after_seq = 0;
};

/// Everything sessions need; owned by shared_ptr so in-flight work keeps it alive.
class ServerContext {
 public:
  ServerContext(boost::asio::io_context& ioc, ServerConfig config, std::shared_ptr<ApiBackend> backend);

  /// Routes, authenticates and runs one request; never throws. Called on a
  /// handler thread.
  Response handle(const Request& request);

  /// Checks a WebSocket upgrade request (route, token, that the checkout or lane
  /// exists). Called on a handler thread; never throws.
  UpgradeDecision decide_upgrade(const Request& request);

  /// Adds Server / keep-alive headers and the content length.
  void finish(Response& res, const Request& request) const;

  void log(LogLevel level, const std::string& message) const;

  /// The WebSocket text of an event, serialised once however many streams send
  /// it (a small cache of the newest events). Any thread.
  std::shared_ptr<const std::string> event_text(const Event& e);

  /// `client` is the peer's address, counted against max_connections_per_client.
  void register_session(SessionBase* s, std::weak_ptr<SessionBase> weak, const boost::asio::ip::address& client);
  void unregister_session(SessionBase* s);
  std::size_t session_count() const;
  /// Open connections from `client`.
  std::size_t client_session_count(const boost::asio::ip::address& client) const;
  /// Calls shutdown() (or force_close()) on every registered session.
  void for_each_session(bool force);

  boost::asio::io_context& ioc;
  const ServerConfig config;
  const std::shared_ptr<ApiBackend> backend;
  const Authenticator auth;
  Metrics metrics;
  Router router;
  boost::asio::thread_pool pool;
  std::atomic<bool> stopping{false};

 private:
  Response dispatch(const Request& request, std::string* route_label);
  UpgradeDecision decide_upgrade(const Request& request, std::string* route_label);

  std::optional<StaticFiles> static_files_;
  std::mutex texts_mutex_;
  std::map<std::pair<std::string, std::int64_t>, std::shared_ptr<const std::string>> texts_;
  std::deque<std::pair<std::string, std::int64_t>> texts_order_;
  mutable std::mutex sessions_mutex_;
  struct Registered {
    std::weak_ptr<SessionBase> session;
    boost::asio::ip::address client;
  };
  std::map<SessionBase*, Registered> sessions_;
};

}  // namespace checkout::http
