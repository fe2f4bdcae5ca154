#pragma once

/// @file
/// The server's own Prometheus metrics (text exposition format 0.0.4).

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include <boost/beast/http/verb.hpp>

namespace checkout::http {

/// Counters and histograms of the HTTP layer; thread-safe.
class Metrics {
 public:
  /// One finished request: `method` from method_label() and `route` the matched
  /// pattern (or "unmatched"), never raw request text, so label cardinality stays bounded.
  void record_request(const std::string& method, const std::string& route, unsigned status,
                      std::chrono::nanoseconds duration);

  /// A request the parser refused (kind: "body_limit", "header_limit", "malformed", "timeout").
  void record_parse_error(const std::string& kind);

  std::atomic<std::int64_t> connections_open{0};
  std::atomic<std::uint64_t> connections_total{0};
  std::atomic<std::uint64_t> connections_rejected{0};
  std::atomic<std::int64_t> websocket_sessions_open{0};
  std::atomic<std::uint64_t> websocket_messages_sent{0};
  std::atomic<std::uint64_t> websocket_clients_dropped{0};

  /// All metrics in text format.
  std::string render() const;

 private:
  static constexpr std::array<double, 10> kBuckets{0.0005, 0.001, 0.0025, 0.005, 0.01,
                                                  0.025, 0.05, 0.1, 0.5, 2.5};
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> buckets{};
    std::uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, unsigned>, std::uint64_t> requests_;
  std::map<std::string, Histogram> durations_;  // by route
  std::map<std::string, std::uint64_t> parse_errors_;
};

/// The method label of a request: a method Beast knows by name, else "other".
/// Clients invent methods freely; a label taken from the raw request would let
/// them grow the metrics (and the server's memory) without bound.
std::string method_label(boost::beast::http::verb method);

/// Escapes a Prometheus label value (backslash, quote, newline).
std::string prometheus_label(const std::string& value);

}  // namespace checkout::http
