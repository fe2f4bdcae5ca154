#include "http/listener.h"

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>

#include "http/http_session.h"

namespace checkout::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;

namespace {

std::string describe(const tcp::endpoint& ep) {
  return ep.address().to_string() + ":" + std::to_string(ep.port());
}

void throw_if(const boost::system::error_code& ec, const char* what, const tcp::endpoint& ep) {
  if (ec) {
    throw std::system_error(ec, std::string("http: cannot ") + what + " " + describe(ep));
  }
}

}  // namespace

Listener::Listener(std::shared_ptr<ServerContext> ctx, tcp::endpoint endpoint)
    : ctx_(std::move(ctx)),
      acceptor_(asio::make_strand(ctx_->ioc)),
      retry_timer_(acceptor_.get_executor()) {
  boost::system::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  throw_if(ec, "open a socket for", endpoint);
  acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  throw_if(ec, "set SO_REUSEADDR on", endpoint);
  acceptor_.bind(endpoint, ec);
  throw_if(ec, "bind", endpoint);
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  throw_if(ec, "listen on", endpoint);
  endpoint_ = acceptor_.local_endpoint(ec);
  throw_if(ec, "read the local address of", endpoint);
}

void Listener::run() {
  asio::dispatch(acceptor_.get_executor(), beast::bind_front_handler(&Listener::do_accept, shared_from_this()));
}

void Listener::stop() {
  asio::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ec;
    self->acceptor_.close(ec);
    self->retry_timer_.cancel();
  });
}

void Listener::do_accept() {
  if (!acceptor_.is_open()) return;
  acceptor_.async_accept(asio::make_strand(ctx_->ioc),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
  if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // Out of descriptors and the like: back off instead of spinning on accept.
    ctx_->log(LogLevel::warning, "accept failed: " + ec.message());
    retry_timer_.expires_after(std::chrono::milliseconds(100));
    retry_timer_.async_wait([self = shared_from_this()](boost::system::error_code wec) {
      if (!wec) self->do_accept();
    });
    return;
  }
  ++ctx_->metrics.connections_total;
  boost::system::error_code pec;
  const auto client = socket.remote_endpoint(pec).address();
  if (ctx_->stopping.load() || ctx_->session_count() >= ctx_->config.limits.max_connections) {
    reject(std::move(socket), "connection limit reached; retry later");
  } else if (ctx_->client_session_count(client) >= ctx_->config.limits.max_connections_per_client) {
    reject(std::move(socket), "too many connections from " + client.to_string() + "; close idle ones and retry");
  } else {
    std::make_shared<HttpSession>(std::move(socket), ctx_)->run();
  }
  do_accept();
}

void Listener::reject(tcp::socket socket, const std::string& why) {
  ++ctx_->metrics.connections_rejected;
  struct Rejection {
    beast::tcp_stream stream;
    Response response;
  };
  const bool stopping = ctx_->stopping.load();
  auto r = std::make_shared<Rejection>(Rejection{
      beast::tcp_stream(std::move(socket)),
      make_problem_response(
          {stopping ? ProblemType::unavailable : ProblemType::too_many_connections,
           stopping ? "server is shutting down" : why,
           {}},
          11, false)});
  r->response.set(beast_http::field::server, ctx_->config.server_name);
  r->response.set(beast_http::field::retry_after, "1");
  r->stream.expires_after(ctx_->config.limits.write_timeout);
  beast_http::async_write(r->stream, r->response, [r](boost::system::error_code, std::size_t) {
    boost::system::error_code ignored;
    r->stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
  });
}

}  // namespace checkout::http
