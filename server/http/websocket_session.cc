#include "http/websocket_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include "http/json_codec.h"

namespace checkout::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

// Replay page size: small enough that a slow client's queue stays bounded.
constexpr std::size_t kPage = 256;

bool is_final_state(const std::string& state) {
  return state == "completed" || state == "canceled" || state == "aborted";
}

}  // namespace

WebsocketSession::WebsocketSession(tcp::socket&& socket, std::shared_ptr<ServerContext> ctx,
                                   UpgradeDecision decision)
    : ws_(std::move(socket)),
      ctx_(std::move(ctx)),
      decision_(std::move(decision)),
      drop_timer_(ws_.get_executor()) {
  ++ctx_->metrics.connections_open;
  ++ctx_->metrics.websocket_sessions_open;
}

WebsocketSession::~WebsocketSession() {
  --ctx_->metrics.websocket_sessions_open;
  --ctx_->metrics.connections_open;
  ctx_->unregister_session(this);
}

void WebsocketSession::run(Request upgrade) {
  boost::system::error_code ec;
  ctx_->register_session(this, weak_from_this(), beast::get_lowest_layer(ws_).socket().remote_endpoint(ec).address());
  // The websocket stream has its own timeouts; the TCP stream's would fight them.
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = std::chrono::seconds(10);
  timeouts.idle_timeout = ctx_->config.limits.websocket_idle_timeout;
  timeouts.keep_alive_pings = true;
  ws_.set_option(timeouts);
  ws_.read_message_max(ctx_->config.limits.websocket_message_bytes);
  ws_.set_option(websocket::stream_base::decorator(
      [name = ctx_->config.server_name](websocket::response_type& res) {
        res.set(beast_http::field::server, name);
      }));
  ws_.async_accept(upgrade, beast::bind_front_handler(&WebsocketSession::on_accept, shared_from_this()));
}

void WebsocketSession::shutdown() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] {
    self->close_with(websocket::close_code::going_away, "server shutting down");
  });
}

void WebsocketSession::force_close() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    beast::get_lowest_layer(self->ws_).socket().close(ec);
  });
}

void WebsocketSession::deliver(const Event& event) {
  if (dropped_.load()) return;
  if (pending_.fetch_add(1) >= ctx_->config.limits.websocket_queue_events) {
    if (!dropped_.exchange(true)) {
      asio::post(ws_.get_executor(), beast::bind_front_handler(&WebsocketSession::drop_slow, shared_from_this()));
    }
    return;
  }
  asio::post(ws_.get_executor(),
             [self = shared_from_this(), o = outgoing(event)]() mutable { self->on_live(std::move(o)); });
}

void WebsocketSession::on_accept(beast::error_code ec) {
  if (ec) {
    end();
    return;
  }
  do_read();
  filling_ = true;
  fill_checkout_ = decision_.initial_checkout;
  std::weak_ptr<WebsocketSession> weak = weak_from_this();
  asio::post(ctx_->pool, [self = shared_from_this(), weak] {
    try {
      auto sub = self->ctx_->backend->subscribe(self->decision_.topic, [weak](const Event& e) {
        if (auto s = weak.lock()) s->deliver(e);
      });
      // Subscribed first, then read the ledger: an event announced in between
      // is in both and is deduplicated by seq.
      const std::string& checkout = self->decision_.initial_checkout;
      std::vector<Event> events;
      bool full = false, finished = false;
      if (!checkout.empty()) {
        if (auto evs = self->ctx_->backend->events(checkout, self->decision_.after_seq, kPage)) {
          events = std::move(*evs);
        }
        full = events.size() >= kPage;
        if (!full && self->decision_.topic.kind == StreamTopic::Kind::checkout) {
          auto c = self->ctx_->backend->get_checkout(checkout);
          const std::int64_t seen = events.empty() ? self->decision_.after_seq : events.back().seq;
          finished = c && is_final_state(c->state) && c->last_seq <= seen;
        }
      }
      asio::post(self->ws_.get_executor(), [self, sub = std::move(sub), checkout, events = std::move(events), full,
                                            finished]() mutable {
        self->on_started(std::move(sub), checkout, std::move(events), full, finished);
      });
    } catch (const std::exception& e) {
      self->ctx_->log(LogLevel::error, std::string("stream start failed: ") + e.what());
      asio::post(self->ws_.get_executor(), [self] {
        self->close_with(websocket::close_code::internal_error, "stream unavailable");
      });
    }
  });
}

void WebsocketSession::on_started(std::unique_ptr<Subscription> sub, std::string checkout, std::vector<Event> events,
                                  bool full, bool finished) {
  if (ended_) return;  // `sub` unsubscribes as it goes out of scope here
  sub_ = std::move(sub);
  if (!checkout.empty()) last_sent_[checkout] = decision_.after_seq;
  on_page(std::move(checkout), std::move(events), full);
  if (finished) {
    close_after_drain_ = true;
    if (!writing_ && queue_.empty()) close_with(websocket::close_code::normal, "checkout finished");
  }
}

void WebsocketSession::do_read() {
  ws_.async_read(read_buffer_, beast::bind_front_handler(&WebsocketSession::on_read, shared_from_this()));
}

void WebsocketSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    end();
    return;
  }
  // Clients have nothing to say on an event stream; their messages are ignored.
  read_buffer_.consume(read_buffer_.size());
  do_read();
}

OutgoingEvent WebsocketSession::outgoing(const Event& e) const {
  return {e.checkout_id, e.seq, e.terminal, ctx_->event_text(e)};
}

void WebsocketSession::on_live(OutgoingEvent event) {
  --pending_;
  if (ended_ || closing_) return;
  if (queue_.size() + held_.size() >= ctx_->config.limits.websocket_queue_events) {
    drop_slow();
    return;
  }
  if (filling_) held_.push_back(std::move(event));
  else accept_event(std::move(event));
}

void WebsocketSession::accept_event(OutgoingEvent event) {
  std::int64_t& last = last_sent_[event.checkout_id];
  if (event.seq <= last) return;  // already sent (replay and live overlap)
  if (event.seq > last + 1) {
    if (!(fill_found_nothing_ && fill_checkout_ == event.checkout_id)) {
      held_.push_back(std::move(event));
      start_fill(held_.back().checkout_id);
      return;
    }
    ctx_->log(LogLevel::warning, "stream: ledger has no events " + std::to_string(last + 1) + ".." +
                                     std::to_string(event.seq - 1) + " of checkout " + event.checkout_id);
  }
  last = event.seq;
  enqueue(event);
}

void WebsocketSession::start_fill(const std::string& checkout) {
  filling_ = true;
  fill_checkout_ = checkout;
  fetch_page();
}

void WebsocketSession::fetch_page() {
  const std::string checkout = fill_checkout_;
  const std::int64_t after = last_sent_[checkout];
  asio::post(ctx_->pool, [self = shared_from_this(), checkout, after] {
    try {
      std::vector<Event> events;
      if (auto evs = self->ctx_->backend->events(checkout, after, kPage)) events = std::move(*evs);
      const bool full = events.size() >= kPage;
      asio::post(self->ws_.get_executor(), [self, checkout, events = std::move(events), full]() mutable {
        self->on_page(checkout, std::move(events), full);
      });
    } catch (const std::exception& e) {
      self->ctx_->log(LogLevel::error, std::string("stream replay failed: ") + e.what());
      asio::post(self->ws_.get_executor(), [self] {
        self->close_with(websocket::close_code::internal_error, "replay failed");
      });
    }
  });
}

void WebsocketSession::on_page(std::string checkout, std::vector<Event> events, bool full) {
  if (ended_ || closing_) return;
  bool found = false;
  if (!checkout.empty()) {
    std::int64_t& last = last_sent_[checkout];
    for (const Event& e : events) {
      if (e.seq <= last) continue;
      last = e.seq;
      found = true;
      enqueue(outgoing(e));
    }
  }
  if (full) {
    if (queue_.size() < kPage) fetch_page();
    else fill_waits_for_drain_ = true;
    return;
  }
  filling_ = false;
  fill_found_nothing_ = !found;
  std::vector<OutgoingEvent> held = std::move(held_);
  held_.clear();
  for (OutgoingEvent& e : held) {
    if (filling_) held_.push_back(std::move(e));
    else accept_event(std::move(e));
  }
  if (!filling_) fill_found_nothing_ = false;
}

void WebsocketSession::enqueue(const OutgoingEvent& event) {
  if (closing_ || ended_) return;
  queue_.push_back(event.text);
  if (decision_.topic.kind == StreamTopic::Kind::checkout && event.terminal) close_after_drain_ = true;
  if (!writing_) do_write();
}

void WebsocketSession::do_write() {
  writing_ = true;
  ws_.text(true);
  ws_.async_write(asio::buffer(*queue_.front()),
                  beast::bind_front_handler(&WebsocketSession::on_write, shared_from_this()));
}

void WebsocketSession::on_write(beast::error_code ec, std::size_t) {
  writing_ = false;
  if (ec) {
    end();
    return;
  }
  ++ctx_->metrics.websocket_messages_sent;
  if (!queue_.empty()) queue_.pop_front();
  if (closing_ || ended_) return;
  if (fill_waits_for_drain_ && queue_.size() < kPage / 2) {
    fill_waits_for_drain_ = false;
    fetch_page();
  }
  if (!queue_.empty()) do_write();
  else if (close_after_drain_ && !filling_) close_with(websocket::close_code::normal, "checkout finished");
}

void WebsocketSession::close_with(websocket::close_code code, const std::string& reason) {
  if (closing_ || ended_) return;
  closing_ = true;
  ws_.async_close(websocket::close_reason(code, reason),
                  [self = shared_from_this()](beast::error_code) {
                    // The read loop sees the peer's close frame (or the error) and ends.
                  });
}

void WebsocketSession::drop_slow() {
  if (ended_ || closing_) return;
  dropped_ = true;
  ++ctx_->metrics.websocket_clients_dropped;
  ctx_->log(LogLevel::warning, "stream: dropping a client " + std::to_string(queue_.size()) + " events behind");
  // Keep only the message being written; the client resumes from its last seq.
  while (queue_.size() > (writing_ ? 1u : 0u)) queue_.pop_back();
  held_.clear();
  close_with(websocket::close_code::try_again_later, "client too slow; reconnect with after_seq");
  // A client that does not read at all never lets the close frame out.
  drop_timer_.expires_after(ctx_->config.limits.write_timeout);
  drop_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec || self->ended_) return;
    beast::error_code ignored;
    beast::get_lowest_layer(self->ws_).socket().close(ignored);
  });
}

void WebsocketSession::end() {
  if (ended_) return;
  ended_ = true;
  drop_timer_.cancel();
  // Unsubscribe on the strand while this object is alive: the backend may wait
  // for a callback in flight, and that callback only posts to this strand.
  sub_.reset();
  held_.clear();
}

}  // namespace checkout::http
