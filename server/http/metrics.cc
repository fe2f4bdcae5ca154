#include "http/metrics.h"

#include <sstream>

namespace checkout::http {

std::string prometheus_label(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out.push_back(c);
  }
  return out;
}

std::string method_label(boost::beast::http::verb method) {
  if (method == boost::beast::http::verb::unknown) return "other";
  const auto name = boost::beast::http::to_string(method);
  return std::string(name.data(), name.size());
}

void Metrics::record_request(const std::string& method, const std::string& route, unsigned status,
                             std::chrono::nanoseconds duration) {
  const double seconds = std::chrono::duration<double>(duration).count();
  std::lock_guard lock(mutex_);
  ++requests_[{method, route, status}];
  Histogram& h = durations_[route];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.buckets[i];
  }
  ++h.count;
  h.sum += seconds;
}

void Metrics::record_parse_error(const std::string& kind) {
  std::lock_guard lock(mutex_);
  ++parse_errors_[kind];
}

std::string Metrics::render() const {
  std::ostringstream out;
  auto gauge = [&](const char* name, const char* help, const char* type, auto value) {
    out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
        << name << ' ' << value << '\n';
  };
  gauge("checkoutd_http_connections_open", "Open HTTP and WebSocket connections.", "gauge",
        connections_open.load());
  gauge("checkoutd_http_connections_total", "Connections accepted.", "counter", connections_total.load());
  gauge("checkoutd_http_connections_rejected_total", "Connections refused over max_connections.", "counter",
        connections_rejected.load());
  gauge("checkoutd_websocket_sessions_open", "Open WebSocket streams.", "gauge", websocket_sessions_open.load());
  gauge("checkoutd_websocket_messages_sent_total", "Events sent on WebSocket streams.", "counter",
        websocket_messages_sent.load());
  gauge("checkoutd_websocket_clients_dropped_total", "WebSocket clients dropped for falling behind.", "counter",
        websocket_clients_dropped.load());

  std::lock_guard lock(mutex_);
  out << "# HELP checkoutd_http_requests_total HTTP requests by method, route and status.\n"
         "# TYPE checkoutd_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    const auto& [method, route, status] = key;
    out << "checkoutd_http_requests_total{method=\"" << prometheus_label(method) << "\",route=\""
        << prometheus_label(route) << "\",status=\"" << status << "\"} " << n << '\n';
  }
  out << "# HELP checkoutd_http_request_duration_seconds Time from parsed request to queued response.\n"
         "# TYPE checkoutd_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : durations_) {
    const std::string label = "route=\"" + prometheus_label(route) + "\"";
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      out << "checkoutd_http_request_duration_seconds_bucket{" << label << ",le=\"" << kBuckets[i] << "\"} "
          << h.buckets[i] << '\n';
    }
    out << "checkoutd_http_request_duration_seconds_bucket{" << label << ",le=\"+Inf\"} " << h.count << '\n'
        << "checkoutd_http_request_duration_seconds_sum{" << label << "} " << h.sum << '\n'
        << "checkoutd_http_request_duration_seconds_count{" << label << "} " << h.count << '\n';
  }
  out << "# HELP checkoutd_http_parse_errors_total Requests refused before routing, by kind.\n"
         "# TYPE checkoutd_http_parse_errors_total counter\n";
  for (const auto& [kind, n] : parse_errors_) {
    out << "checkoutd_http_parse_errors_total{kind=\"" << prometheus_label(kind) << "\"} " << n << '\n';
  }
  return out.str();
}

}  // namespace checkout::http
