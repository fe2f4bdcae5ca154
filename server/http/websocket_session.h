#pragma once

/// @file
/// One WebSocket event stream (a checkout's or a lane's).
///
/// Guarantees to the client: every event once, in seq order per checkout, from
/// after_seq on. It subscribes to live events first, then replays the durable
/// events from the ledger page by page, holding live events meanwhile; a live
/// event that skips a seq triggers another replay from the last one sent, so
/// neither the subscribe/replay race nor a late subscription leaves a gap.
/// Writes go through one queue (never two outstanding async_write). A client
/// that lets Limits::websocket_queue_events pile up is dropped with close code
/// 1013 and can resume with after_seq; the runner never waits for a client.

#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "http/server_context.h"

namespace checkout::http {

/// An event ready to send: its identity and its JSON text, the text shared by
/// every stream that sends it.
struct OutgoingEvent {
  std::string checkout_id;
  std::int64_t seq = 0;
  bool terminal = false;
  std::shared_ptr<const std::string> text;
};

class WebsocketSession : public SessionBase, public std::enable_shared_from_this<WebsocketSession> {
 public:
  /// @pre `socket` runs on its own strand.
  WebsocketSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<ServerContext> ctx,
                   UpgradeDecision decision);
  ~WebsocketSession() override;

  /// Registers with the server, answers the upgrade request and starts streaming.
  void run(Request upgrade);

  void shutdown() override;
  void force_close() override;

  /// Queues a live event (any thread, never blocks).
  void deliver(const Event& event);

 private:
  void on_accept(boost::beast::error_code ec);
  void on_started(std::unique_ptr<Subscription> sub, std::string checkout, std::vector<Event> events,
                  bool full, bool finished);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void on_live(OutgoingEvent event);
  void accept_event(OutgoingEvent event);
  void start_fill(const std::string& checkout);
  void fetch_page();
  void on_page(std::string checkout, std::vector<Event> events, bool full);
  void enqueue(const OutgoingEvent& event);
  OutgoingEvent outgoing(const Event& e) const;
  void do_write();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void close_with(boost::beast::websocket::close_code code, const std::string& reason);
  void drop_slow();
  void end();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  std::shared_ptr<ServerContext> ctx_;
  UpgradeDecision decision_;
  std::unique_ptr<Subscription> sub_;
  boost::beast::flat_buffer read_buffer_;
  boost::asio::steady_timer drop_timer_;

  std::deque<std::shared_ptr<const std::string>> queue_;          // front is being written while writing_
  std::map<std::string, std::int64_t> last_sent_;  // seq per checkout id
  std::vector<OutgoingEvent> held_;                // live events waiting for a replay
  std::string fill_checkout_;              // replay in progress for this checkout
  bool filling_ = false;
  bool fill_waits_for_drain_ = false;
  bool fill_found_nothing_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool close_after_drain_ = false;
  bool ended_ = false;
  std::atomic<std::size_t> pending_{0};    // live events posted, not yet on the strand
  std::atomic<bool> dropped_{false};
};

}  // namespace checkout::http
