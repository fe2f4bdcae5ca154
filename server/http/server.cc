#include "http/server.h"

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

#include "http/listener.h"
#include "http/server_context.h"

namespace checkout::http {

namespace asio = boost::asio;

struct Server::Impl {
  std::shared_ptr<ServerContext> ctx;
  std::shared_ptr<Listener> listener;
  asio::steady_timer stop_timer;
  std::chrono::steady_clock::time_point stop_started;

  Impl(asio::io_context& ioc, ServerConfig config, std::shared_ptr<ApiBackend> backend)
      : ctx(std::make_shared<ServerContext>(ioc, std::move(config), std::move(backend))),
        stop_timer(asio::make_strand(ioc)) {}

  // Polls until every connection is gone, forcing the rest after the grace time;
  // the timer then stops too, so the io_context runs out of server work.
  static void watch_stop(std::shared_ptr<Impl> self) {
    self->stop_timer.expires_after(std::chrono::milliseconds(20));
    self->stop_timer.async_wait([self](boost::system::error_code ec) {
      if (ec) return;
      if (self->ctx->session_count() == 0) {
        self->ctx->log(LogLevel::info, "stopped: all connections closed");
        return;
      }
      if (std::chrono::steady_clock::now() - self->stop_started >= self->ctx->config.limits.shutdown_grace) {
        self->ctx->log(LogLevel::warning, "stop: closing " + std::to_string(self->ctx->session_count()) +
                                              " connections still open after the grace time");
        self->ctx->for_each_session(true);
      }
      watch_stop(self);
    });
  }
};

Server::Server(asio::io_context& ioc, ServerConfig config, std::shared_ptr<ApiBackend> backend)
    : impl_(std::make_shared<Impl>(ioc, std::move(config), std::move(backend))) {}

Server::~Server() {
  stop();
  // Handler threads may still hold requests; they finish before the context goes.
  impl_->ctx->pool.join();
}

void Server::start() {
  if (impl_->listener) throw std::logic_error("Server::start called twice");
  impl_->listener = std::make_shared<Listener>(impl_->ctx, impl_->ctx->config.endpoint);
  impl_->listener->run();
  const auto ep = impl_->listener->local_endpoint();
  impl_->ctx->log(LogLevel::info, "listening on http://" + ep.address().to_string() + ":" + std::to_string(ep.port()));
}

asio::ip::tcp::endpoint Server::local_endpoint() const {
  if (!impl_->listener) throw std::logic_error("Server::local_endpoint before start");
  return impl_->listener->local_endpoint();
}

void Server::stop() {
  if (impl_->ctx->stopping.exchange(true)) return;
  // One handler does it all: it arms the watch timer before it returns, so the
  // io_context never sees a moment without work (run() would return early and
  // strand the responses still being computed).
  asio::post(impl_->stop_timer.get_executor(), [self = impl_] {
    self->ctx->log(LogLevel::info, "stopping: " + std::to_string(self->ctx->session_count()) + " connections open");
    self->stop_started = std::chrono::steady_clock::now();
    Impl::watch_stop(self);
    if (self->listener) self->listener->stop();
    self->ctx->for_each_session(false);
  });
}

std::size_t Server::open_connections() const { return impl_->ctx->session_count(); }

}  // namespace checkout::http
