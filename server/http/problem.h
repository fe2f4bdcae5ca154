#pragma once

/// @file
/// RFC 9457 problem details (`application/problem+json`) with stable type URIs.

#include <stdexcept>
#include <string>
#include <string_view>

#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

namespace checkout::http {

namespace beast_http = boost::beast::http;

/// The request and response types of the whole HTTP layer.
using Request = beast_http::request<beast_http::string_body>;
using Response = beast_http::response<beast_http::string_body>;

/// Beast 1.74's string_view is boost's; the rest of the code speaks std.
inline std::string_view to_std(boost::beast::string_view s) { return {s.data(), s.size()}; }

/// The stable problem types. Their URIs ("urn:checkoutd:problem:<slug>") are part
/// of the API: clients switch on them, so never rename one.
enum class ProblemType {
  malformed_request,        ///< 400: not parseable HTTP, bad JSON, bad query value
  invalid_request,          ///< 400: parseable but wrong content
  missing_idempotency_key,  ///< 400
  unauthorized,             ///< 401: missing or unknown bearer token
  forbidden,                ///< 403: the token's role may not do this
  not_found,                ///< 404
  method_not_allowed,       ///< 405
  request_timeout,          ///< 408
  lane_busy,                ///< 409
  idempotency_key_in_flight,///< 409
  checkout_final,           ///< 409: cancel of a finished checkout
  checkout_not_waiting,     ///< 409: resume of a checkout not in needs_attention
  body_too_large,           ///< 413
  unsupported_media_type,   ///< 415
  idempotency_key_mismatch, ///< 422
  upgrade_required,         ///< 426: a stream URL fetched without WebSocket
  headers_too_large,        ///< 431
  internal_error,           ///< 500
  unavailable,              ///< 503: backend part not wired, or shutting down
  too_many_connections,     ///< 503
};

/// The URI of a problem type, e.g. "urn:checkoutd:problem:lane-busy".
std::string problem_type_uri(ProblemType type);

/// The HTTP status a problem type is always sent with.
beast_http::status problem_status(ProblemType type);

/// A problem to report; `extra` members are merged into the JSON body.
struct Problem {
  ProblemType type = ProblemType::internal_error;
  std::string detail;
  nlohmann::json extra = nlohmann::json::object();
};

/// Thrown by request handlers to answer with a problem.
class ProblemError : public std::runtime_error {
 public:
  explicit ProblemError(Problem problem)
      : std::runtime_error(problem.detail), problem_(std::move(problem)) {}
  ProblemError(ProblemType type, std::string detail)
      : ProblemError(Problem{type, std::move(detail), nlohmann::json::object()}) {}
  const Problem& problem() const { return problem_; }

 private:
  Problem problem_;
};

/// The problem as a JSON object: type, title, status, detail (+ extra, + instance
/// when non-empty).
nlohmann::json problem_json(const Problem& problem, std::string_view instance = {});

/// A complete response carrying the problem, for a request of HTTP `version`.
/// @param keep_alive false adds `Connection: close`.
Response make_problem_response(const Problem& problem, unsigned version, bool keep_alive,
                               std::string_view instance = {});

}  // namespace checkout::http
