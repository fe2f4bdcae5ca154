#pragma once

/// @file
/// The JSON shapes of the API resources (the schemas in openapi.json).

#include <string>

#include <nlohmann/json.hpp>

#include "http/api_backend.h"

namespace checkout::http {

/// "/v1/checkouts/<id>" with the id percent-encoded.
std::string checkout_url(const std::string& id);

/// "/v1/checkouts/<id>/artifacts/<name>", both percent-encoded.
std::string artifact_url(const std::string& checkout_id, const std::string& name);

/// Percent-encodes everything but RFC 3986 unreserved characters.
std::string percent_encode(const std::string& in);

nlohmann::json to_json(const Event& e);
nlohmann::json to_json(const LineItem& i);
nlohmann::json to_json(const Failure& f);
nlohmann::json to_json(const Checkout& c);
nlohmann::json to_json(const CheckoutSummary& c);
nlohmann::json to_json(const TotalsRow& t);
nlohmann::json to_json(const Lane& l);
nlohmann::json to_json(const PluginInfo& p);
nlohmann::json to_json(const Health& h);

/// The WebSocket text message of one event: to_json(e) serialised.
std::string event_message(const Event& e);

/// A JSON text that never throws on invalid UTF-8 (replaces it).
std::string dump(const nlohmann::json& j);

}  // namespace checkout::http
