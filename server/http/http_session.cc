#include "http/http_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "http/websocket_session.h"

namespace checkout::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;

std::size_t read_buffer_bytes(const Limits& limits) {
  // The header block plus room for the start of a pipelined request or a chunk
  // header; a body passes through in pieces of this size.
  return std::size_t{limits.header_bytes} + 16 * 1024;
}

HttpSession::HttpSession(tcp::socket&& socket, std::shared_ptr<ServerContext> ctx)
    : stream_(std::move(socket)), buffer_(read_buffer_bytes(ctx->config.limits)), ctx_(std::move(ctx)) {
  ++ctx_->metrics.connections_open;
}

HttpSession::~HttpSession() {
  --ctx_->metrics.connections_open;
  ctx_->unregister_session(this);
}

void HttpSession::run() {
  boost::system::error_code ec;
  ctx_->register_session(this, weak_from_this(), stream_.socket().remote_endpoint(ec).address());
  asio::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
}

void HttpSession::shutdown() {
  asio::post(stream_.get_executor(), [self = shared_from_this()] {
    if (self->closed_) return;
    self->closing_ = true;
    // An idle keep-alive read is abandoned; a request in flight still gets its answer.
    if (self->reading_) self->stream_.socket().cancel();
    else self->close_when_idle();
  });
}

void HttpSession::force_close() {
  asio::post(stream_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->closed_ = true;
    self->stream_.socket().close(ec);
  });
}

void HttpSession::do_read() {
  if (closing_ || closed_ || ctx_->stopping.load()) {
    close_when_idle();
    return;
  }
  parser_.emplace();
  parser_->body_limit(ctx_->config.limits.body_bytes);
  parser_->header_limit(ctx_->config.limits.header_bytes);
  stream_.expires_after(ctx_->config.limits.idle_timeout);
  reading_ = true;
  beast_http::async_read(stream_, buffer_, *parser_,
                         beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

void HttpSession::refuse(ProblemType type, const std::string& detail, const char* metric) {
  ctx_->metrics.record_parse_error(metric);
  Response res = make_problem_response({type, detail, {}}, 11, false);
  res.set(beast_http::field::server, ctx_->config.server_name);
  queue(std::move(res));
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
  reading_ = false;
  if (closed_) return;
  if (ec == beast_http::error::end_of_stream || ec == asio::error::operation_aborted) {
    close_when_idle();
    return;
  }
  if (ec == beast::error::timeout) {
    // The stream closed the socket already; nothing can be sent.
    if (parser_ && parser_->got_some()) ctx_->metrics.record_parse_error("timeout");
    closed_ = true;
    return;
  }
  if (ec == beast_http::error::body_limit) {
    refuse(ProblemType::body_too_large,
           "request body exceeds " + std::to_string(ctx_->config.limits.body_bytes) + " bytes", "body_limit");
    return;
  }
  if (ec == beast_http::error::buffer_overflow) {
    refuse(ProblemType::headers_too_large,
           "a request line, header, chunk header (with its extensions) or trailer exceeds " +
               std::to_string(read_buffer_bytes(ctx_->config.limits)) + " bytes",
           "buffer_limit");
    return;
  }
  if (ec == beast_http::error::header_limit) {
    refuse(ProblemType::headers_too_large,
           "request header exceeds " + std::to_string(ctx_->config.limits.header_bytes) + " bytes",
           "header_limit");
    return;
  }
  if (ec.category() == beast_http::make_error_code(beast_http::error::bad_target).category()) {
    refuse(ProblemType::malformed_request, "malformed HTTP request: " + ec.message(), "malformed");
    return;
  }
  if (ec) {
    // Reset by peer and the like: nobody to answer.
    closing_ = true;
    close_when_idle();
    return;
  }

  Request req = parser_->release();
  // RFC 9112 6.3: a request whose Transfer-Encoding does not end in chunked has no
  // knowable length. Beast reads no body then, and the bytes would be taken for
  // the next request (request smuggling): refuse and close.
  if (req.count(beast_http::field::transfer_encoding) > 0 && !req.chunked()) {
    refuse(ProblemType::malformed_request, "Transfer-Encoding must end with chunked", "transfer_encoding");
    return;
  }
  if (beast::websocket::is_upgrade(req)) {
    start_upgrade(std::move(req));
    return;
  }
  busy_ = true;
  asio::post(ctx_->pool, [self = shared_from_this(), req = std::move(req)]() {
    Response res = self->ctx_->handle(req);
    asio::post(self->stream_.get_executor(), [self, res = std::move(res)]() mutable {
      self->on_response(std::move(res));
    });
  });
}

void HttpSession::on_response(Response res) {
  busy_ = false;
  queue(std::move(res));
  if (!closing_ && !reading_ && queue_.size() < ctx_->config.limits.pipeline_depth) do_read();
}

void HttpSession::queue(Response res) {
  if (closed_) return;
  if (!res.keep_alive() || ctx_->stopping.load()) {
    res.keep_alive(false);
    closing_ = true;
  }
  queue_.push_back(std::move(res));
  if (!writing_) do_write();
}

void HttpSession::do_write() {
  writing_ = true;
  Response& res = queue_.front();
  stream_.expires_after(ctx_->config.limits.write_timeout);
  beast_http::async_write(stream_, res,
                          beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), res.need_eof()));
}

void HttpSession::on_write(bool close, beast::error_code ec, std::size_t) {
  writing_ = false;
  if (closed_) return;
  if (ec) {
    closed_ = true;
    stream_.socket().close(ec);
    return;
  }
  queue_.pop_front();
  if (close) {
    closing_ = true;
    close_when_idle();
    return;
  }
  if (!queue_.empty()) {
    do_write();
    return;
  }
  if (pending_upgrade_) {
    auto [req, decision] = std::move(*pending_upgrade_);
    pending_upgrade_.reset();
    do_upgrade(std::move(req), std::move(decision));
    return;
  }
  if (closing_ || ctx_->stopping.load()) {
    closing_ = true;
    if (reading_) stream_.socket().cancel();
    else close_when_idle();
    return;
  }
  if (!reading_ && !busy_) do_read();
}

void HttpSession::start_upgrade(Request req) {
  busy_ = true;
  asio::post(ctx_->pool, [self = shared_from_this(), req = std::move(req)]() mutable {
    UpgradeDecision decision = self->ctx_->decide_upgrade(req);
    asio::post(self->stream_.get_executor(),
               [self, req = std::move(req), decision = std::move(decision)]() mutable {
                 self->on_upgrade_decision(std::move(req), std::move(decision));
               });
  });
}

void HttpSession::on_upgrade_decision(Request req, UpgradeDecision decision) {
  busy_ = false;
  if (closed_) return;
  if (!decision.refusal && ctx_->stopping.load()) {
    decision.refusal = make_problem_response({ProblemType::unavailable, "server is shutting down", {}},
                                             req.version(), false);
    ctx_->finish(*decision.refusal, req);
  }
  if (decision.refusal) {
    decision.refusal->keep_alive(false);
    queue(std::move(*decision.refusal));
    return;
  }
  if (writing_ || !queue_.empty()) {
    pending_upgrade_.emplace(std::move(req), std::move(decision));
    return;
  }
  do_upgrade(std::move(req), std::move(decision));
}

void HttpSession::do_upgrade(Request req, UpgradeDecision decision) {
  // From here the socket belongs to the WebSocket session; this object dies
  // once the last handler holding it returns.
  closed_ = true;
  stream_.expires_never();
  std::make_shared<WebsocketSession>(stream_.release_socket(), ctx_, std::move(decision))->run(std::move(req));
}

void HttpSession::close_when_idle() {
  closing_ = true;
  if (closed_ || writing_ || busy_ || !queue_.empty()) return;
  do_close();
}

void HttpSession::do_close() {
  closed_ = true;
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (!ec) do_linger();
}

// A lingering close (as HTTP servers have long done): a client may still be
// sending, e.g. the rest of a body we refused with 413 or 431. Closing with its
// bytes unread would make the kernel reset the connection, and a reset can
// destroy our answer in the client's receive buffer before it reads it. So read
// and drop what still comes, until the client closes, for at most a second and
// 256 KB; then close.
void HttpSession::do_linger() {
  if (lingered_ == 0) stream_.expires_after(std::chrono::seconds(1));
  stream_.async_read_some(asio::buffer(discard_),
                          beast::bind_front_handler(&HttpSession::on_linger, shared_from_this()));
}

void HttpSession::on_linger(beast::error_code ec, std::size_t bytes) {
  lingered_ += bytes;
  if (!ec && lingered_ < 256 * 1024) return do_linger();
  beast::error_code ignored;
  stream_.socket().close(ignored);
}

}  // namespace checkout::http
