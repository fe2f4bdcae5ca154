#pragma once

/// @file
/// The routes of API v1, /metrics and /openapi.json.

#include "http/router.h"

namespace checkout::http {

class ServerContext;

/// Registers every route on `router`; handlers keep a reference to `ctx`.
void add_api_routes(Router& router, ServerContext& ctx);

/// Parses a non-negative integer query value named `name`.
/// @throws ProblemError(malformed_request) naming the parameter.
std::int64_t parse_count(const std::string& name, const std::string& value);

}  // namespace checkout::http
