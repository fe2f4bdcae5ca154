#pragma once

/// @file
/// The OpenAPI 3.1 description of the API (served at /openapi.json).

#include <nlohmann/json.hpp>

#include "http/router.h"

namespace checkout::http {

/// The document: every route of `router` with its parameters, responses and
/// schemas. A route the document does not describe makes this throw
/// std::logic_error naming it, so a new route cannot ship undocumented.
nlohmann::json openapi_document(const Router& router);

}  // namespace checkout::http
