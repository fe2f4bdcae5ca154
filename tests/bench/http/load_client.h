#pragma once

// Load generators for the HTTP layer: N keep-alive connections issuing one GET
// after another, and N WebSocket clients reading one stream. Async Beast on one
// client thread; latencies per request / per message.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <boost/asio/ip/tcp.hpp>

namespace checkout::http::bench {

/// Latency percentiles of a sample, in microseconds.
struct Percentiles {
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> samples_us);

struct HttpLoadResult {
  std::uint64_t requests = 0;  ///< answered 2xx (or 304 when revalidating)
  std::uint64_t errors = 0;    ///< other status or broken connection
  std::string first_error;     ///< what the first error was
  double seconds = 0;
  Percentiles latency_us;
  double requests_per_second() const { return seconds > 0 ? requests / seconds : 0; }
};

/// `connections` clients GET `target` back to back for `duration`. With
/// `if_none_match`, every request carries it and 304 counts as an answer.
HttpLoadResult run_http_load(const boost::asio::ip::tcp::endpoint& ep, const std::string& target,
                             const std::string& token, int connections, std::chrono::milliseconds duration,
                             const std::string& if_none_match = "");

struct StreamLoadResult {
  int clients = 0;
  int clients_complete = 0;          ///< saw a gapless run ending with the terminal event
  std::uint64_t messages = 0;        ///< over all clients
  double seconds = 0;                ///< first connect done -> last client done
  Percentiles delivery_ms;           ///< event time -> arrival, wall clock (same host)
  std::string problem;               ///< first gap / duplicate / error seen, if any
};

/// Connects `clients` WebSocket clients to `target`, calls `after_connect`
/// (which should make events flow, e.g. start a checkout), then reads until
/// each client has seen an event with "terminal": true for the checkout named
/// by the first event, or `timeout` passes.
StreamLoadResult run_stream_load(const boost::asio::ip::tcp::endpoint& ep, const std::string& target,
                                 const std::string& token, int clients, const std::function<void()>& after_connect,
                                 std::chrono::milliseconds timeout);

}  // namespace checkout::http::bench
