#include "load_client.h"

#include <algorithm>
#include <memory>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace checkout::http::bench {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

Percentiles percentiles(std::vector<double> s) {
  Percentiles p;
  if (s.empty()) return p;
  std::sort(s.begin(), s.end());
  auto at = [&](double q) { return s[std::min(s.size() - 1, static_cast<std::size_t>(q * (s.size() - 1) + 0.5))]; };
  p.p50 = at(0.50);
  p.p90 = at(0.90);
  p.p99 = at(0.99);
  p.max = s.back();
  return p;
}

namespace {

struct HttpWorker : std::enable_shared_from_this<HttpWorker> {
  HttpWorker(asio::io_context& ioc, const tcp::endpoint& ep, bhttp::request<bhttp::empty_body> req, Clock::time_point end,
             HttpLoadResult& result, std::vector<double>& lat)
      : stream(ioc), ep(ep), req(std::move(req)), end(end), result(result), lat(lat) {}

  void fail(const std::string& what) {
    if (result.errors++ == 0) result.first_error = what;
  }
  void start() {
    stream.async_connect(ep, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->fail("connect: " + ec.message());
      self->send();
    });
  }
  void send() {
    if (Clock::now() >= end) return;
    t0 = Clock::now();
    bhttp::async_write(stream, req, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->fail("write: " + ec.message());
      self->res = {};
      bhttp::async_read(self->stream, self->buffer, self->res, [self](beast::error_code ec2, std::size_t) {
        if (ec2) return self->fail("read: " + ec2.message());
        const bool revalidated = self->accept_304 && self->res.result() == bhttp::status::not_modified;
        if (self->res.result_int() / 100 == 2 || revalidated) {
          ++self->result.requests;
          self->lat.push_back(std::chrono::duration<double, std::micro>(Clock::now() - self->t0).count());
        } else {
          self->fail("status " + std::to_string(self->res.result_int()) + ": " + self->res.body().substr(0, 200));
        }
        self->send();
      });
    });
  }
  bool accept_304 = false;

  beast::tcp_stream stream;
  tcp::endpoint ep;
  bhttp::request<bhttp::empty_body> req;
  bhttp::response<bhttp::string_body> res;
  beast::flat_buffer buffer;
  Clock::time_point end, t0;
  HttpLoadResult& result;
  std::vector<double>& lat;
};

// Milliseconds since the epoch of "2026-12-14T02:03:04.567Z".
double epoch_ms(const std::string& t) {
  std::tm tm{};
  if (t.size() < 19 || !strptime(t.c_str(), "%Y-%m-%dT%H:%M:%S", &tm)) return 0;
  double ms = static_cast<double>(timegm(&tm)) * 1000.0;
  if (t.size() > 20 && t[19] == '.') ms += std::stod("0" + t.substr(19, t.find_first_not_of("0123456789", 20) - 19)) * 1000;
  return ms;
}

double now_epoch_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct WsWorker : std::enable_shared_from_this<WsWorker> {
  WsWorker(asio::io_context& ioc, StreamLoadResult& r, std::vector<double>& lat) : ws(ioc), result(r), lat(lat) {}

  void read() {
    ws.async_read(buffer, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (!self->done && self->result.problem.empty()) self->result.problem = "stream ended early: " + ec.message();
        if (!self->done && ++*self->ended == self->result.clients) self->guard->cancel();
        return;
      }
      const auto m = nlohmann::json::parse(beast::buffers_to_string(self->buffer.data()));
      self->buffer.consume(self->buffer.size());
      self->lat.push_back(now_epoch_ms() - epoch_ms(m.value("time", "")));
      ++self->result.messages;
      const std::string id = m["checkout_id"];
      const std::int64_t seq = m["seq"];
      if (self->checkout.empty()) self->checkout = id;
      if (id == self->checkout) {
        if (seq != self->last + 1 && self->result.problem.empty())
          self->result.problem = "gap or duplicate: seq " + std::to_string(seq) + " after " + std::to_string(self->last);
        self->last = seq;
        if (m.value("terminal", false)) {
          self->done = true;
          ++self->result.clients_complete;
          self->finished_at = Clock::now();
          if (++*self->ended == self->result.clients) self->guard->cancel();
          beast::error_code ignored;
          beast::get_lowest_layer(self->ws).socket().close(ignored);
          return;
        }
      }
      self->read();
    });
  }

  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  StreamLoadResult& result;
  std::vector<double>& lat;
  std::string checkout;
  std::int64_t last = 0;
  bool done = false;
  Clock::time_point finished_at;
  asio::steady_timer* guard = nullptr;
  int* ended = nullptr;  // clients finished, either way
};

}  // namespace

HttpLoadResult run_http_load(const tcp::endpoint& ep, const std::string& target, const std::string& token,
                             int connections, std::chrono::milliseconds duration, const std::string& if_none_match) {
  asio::io_context ioc;
  HttpLoadResult result;
  std::vector<double> lat;
  bhttp::request<bhttp::empty_body> req{bhttp::verb::get, target, 11};
  req.set(bhttp::field::host, "127.0.0.1");
  if (!token.empty()) req.set(bhttp::field::authorization, "Bearer " + token);
  const auto t0 = Clock::now();
  const auto end = t0 + duration;
  if (!if_none_match.empty()) req.set(bhttp::field::if_none_match, if_none_match);
  for (int i = 0; i < connections; ++i) {
    auto w = std::make_shared<HttpWorker>(ioc, ep, req, end, result, lat);
    w->accept_304 = !if_none_match.empty();
    w->start();
  }
  ioc.run();
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  result.latency_us = percentiles(std::move(lat));
  return result;
}

StreamLoadResult run_stream_load(const tcp::endpoint& ep, const std::string& target, const std::string& token,
                                 int clients, const std::function<void()>& after_connect,
                                 std::chrono::milliseconds timeout) {
  asio::io_context ioc;
  StreamLoadResult result;
  result.clients = clients;
  std::vector<double> lat;
  std::vector<std::shared_ptr<WsWorker>> workers;
  for (int i = 0; i < clients; ++i) {
    auto w = std::make_shared<WsWorker>(ioc, result, lat);
    beast::get_lowest_layer(w->ws).connect(ep);
    w->ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& r) {
      r.set(bhttp::field::authorization, "Bearer " + token);
    }));
    w->ws.handshake("127.0.0.1", target);
    workers.push_back(std::move(w));
  }
  asio::steady_timer guard(ioc, timeout);
  int ended = 0;
  for (auto& w : workers) {
    w->guard = &guard;
    w->ended = &ended;
    w->read();
  }
  const auto t0 = Clock::now();
  after_connect();
  guard.async_wait([&](beast::error_code ec) {
    if (ec) return;
    if (result.problem.empty()) result.problem = "timed out";
    for (auto& w : workers) {
      beast::error_code ignored;
      beast::get_lowest_layer(w->ws).socket().close(ignored);
    }
  });
  // Runs until every client has finished (the last one cancels the guard).
  ioc.run();
  Clock::time_point last = t0;
  for (auto& w : workers) last = std::max(last, w->finished_at);
  result.seconds = std::chrono::duration<double>(last - t0).count();
  result.delivery_ms = percentiles(std::move(lat));
  return result;
}

}  // namespace checkout::http::bench
