#include "http/problem.h"

namespace checkout::http {
namespace {

struct TypeInfo {
  const char* slug;
  const char* title;
  beast_http::status status;
};

TypeInfo info(ProblemType type) {
  using S = beast_http::status;
  switch (type) {
    case ProblemType::malformed_request: return {"malformed-request", "Malformed request", S::bad_request};
    case ProblemType::invalid_request: return {"invalid-request", "Invalid request", S::bad_request};
    case ProblemType::missing_idempotency_key:
      return {"missing-idempotency-key", "Idempotency-Key header required", S::bad_request};
    case ProblemType::unauthorized: return {"unauthorized", "Authentication required", S::unauthorized};
    case ProblemType::forbidden: return {"forbidden", "Role not allowed", S::forbidden};
    case ProblemType::not_found: return {"not-found", "Not found", S::not_found};
    case ProblemType::method_not_allowed:
      return {"method-not-allowed", "Method not allowed", S::method_not_allowed};
    case ProblemType::request_timeout: return {"request-timeout", "Request timeout", S::request_timeout};
    case ProblemType::lane_busy: return {"lane-busy", "Lane busy", S::conflict};
    case ProblemType::idempotency_key_in_flight:
      return {"idempotency-key-in-flight", "Request with this Idempotency-Key still in progress", S::conflict};
    case ProblemType::checkout_final: return {"checkout-final", "Checkout already finished", S::conflict};
    case ProblemType::checkout_not_waiting:
      return {"checkout-not-waiting", "Checkout is not waiting for a person", S::conflict};
    case ProblemType::body_too_large: return {"body-too-large", "Request body too large", S::payload_too_large};
    case ProblemType::unsupported_media_type:
      return {"unsupported-media-type", "Unsupported media type", S::unsupported_media_type};
    case ProblemType::idempotency_key_mismatch:
      return {"idempotency-key-mismatch", "Idempotency-Key reused with another body", S::unprocessable_entity};
    case ProblemType::upgrade_required: return {"upgrade-required", "WebSocket upgrade required", S::upgrade_required};
    case ProblemType::headers_too_large:
      return {"headers-too-large", "Request headers too large", S::request_header_fields_too_large};
    case ProblemType::internal_error: return {"internal-error", "Internal server error", S::internal_server_error};
    case ProblemType::unavailable: return {"unavailable", "Service unavailable", S::service_unavailable};
    case ProblemType::too_many_connections:
      return {"too-many-connections", "Too many connections", S::service_unavailable};
  }
  return {"internal-error", "Internal server error", S::internal_server_error};
}

}  // namespace

std::string problem_type_uri(ProblemType type) {
  return std::string("urn:checkoutd:problem:") + info(type).slug;
}

beast_http::status problem_status(ProblemType type) { return info(type).status; }

nlohmann::json problem_json(const Problem& problem, std::string_view instance) {
  const TypeInfo ti = info(problem.type);
  nlohmann::json j = problem.extra.is_object() ? problem.extra : nlohmann::json::object();
  j["type"] = problem_type_uri(problem.type);
  j["title"] = ti.title;
  j["status"] = static_cast<unsigned>(ti.status);
  j["detail"] = problem.detail.empty() ? std::string(ti.title) : problem.detail;
  if (!instance.empty()) j["instance"] = std::string(instance);
  return j;
}

Response make_problem_response(const Problem& problem, unsigned version, bool keep_alive,
                               std::string_view instance) {
  Response res{problem_status(problem.type), version};
  res.set(beast_http::field::content_type, "application/problem+json");
  res.set(beast_http::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  // dump with replace: a detail quoting bad client bytes must not throw here.
  res.body() = problem_json(problem, instance).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  res.prepare_payload();
  return res;
}

}  // namespace checkout::http
