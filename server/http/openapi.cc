#include "http/openapi.h"

#include <map>
#include <stdexcept>

#include "http/problem.h"

namespace checkout::http {
namespace {

using nlohmann::json;

json ref(const char* name) { return {{"$ref", std::string("#/components/schemas/") + name}}; }
json str() { return {{"type", "string"}}; }
json integer() { return {{"type", "integer"}}; }
json boolean() { return {{"type", "boolean"}}; }
json array(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json nullable(json t) { return {{"oneOf", json::array({std::move(t), {{"type", "null"}}})}}; }

json object(json props, std::vector<std::string> required = {}) {
  json o = {{"type", "object"}, {"properties", std::move(props)}};
  if (!required.empty()) o["required"] = required;
  return o;
}

json schemas() {
  json s;
  s["Problem"] = object({{"type", {{"type", "string"}, {"description", "stable URI, urn:checkoutd:problem:<slug>"}}},
                         {"title", str()},
                         {"status", integer()},
                         {"detail", str()},
                         {"instance", str()}},
                        {"type", "title", "status", "detail"});
  s["Event"] = object({{"checkout_id", str()},
                       {"lane", str()},
                       {"seq", {{"type", "integer"}, {"description", "1, 2, ... per checkout, no gaps"}}},
                       {"type", str()},
                       {"time", {{"type", "string"}, {"format", "date-time"}}},
                       {"terminal", {{"type", "boolean"}, {"description", "last event of its checkout"}}},
                       {"payload", {{"type", "object"}}},
                       {"artifact_url", {{"type", "string"}, {"description", "when payload.artifact names one"}}}},
                      {"checkout_id", "lane", "seq", "type", "time", "terminal", "payload"});
  s["LineItem"] = object({{"line", integer()},
                          {"checkout_id", str()},
                          {"lane", str()},
                          {"gtin14", str()},
                          {"symbology", str()},
                          {"raw_text", str()},
                          {"name", str()},
                          {"price_cents", nullable(integer())},
                          {"currency", str()},
                          {"time", str()},
                          {"event_seq", integer()},
                          {"voided", boolean()}});
  s["Failure"] = object({{"checkout_id", str()},
                         {"lane", str()},
                         {"kind", str()},
                         {"message", str()},
                         {"needs_person", boolean()},
                         {"time", str()},
                         {"event_seq", integer()}});
  s["Artifact"] = object({{"name", str()},
                          {"kind", {{"type", "string"}, {"enum", {"grasp_overlay", "barcode_crop"}}}},
                          {"content_type", str()},
                          {"event_seq", integer()},
                          {"url", str()}});
  s["State"] = {{"type", "string"},
                {"enum",
                 {"accepted", "executing", "needs_attention", "canceling", "completed", "canceled", "aborted"}}};
  s["Checkout"] = object({{"id", str()},
                          {"url", str()},
                          {"lane", str()},
                          {"state", ref("State")},
                          {"reason", str()},
                          {"created_at", str()},
                          {"updated_at", str()},
                          {"last_seq", integer()},
                          {"items", array(ref("LineItem"))},
                          {"failures", array(ref("Failure"))},
                          {"artifacts", array(ref("Artifact"))},
                          {"totals", object({{"items", integer()}, {"total_cents", integer()}, {"currency", str()}})},
                          {"request", {{"type", "object"}}},
                          {"links", {{"type", "object"}}}},
                         {"id", "lane", "state", "items", "failures", "totals"});
  s["CheckoutSummary"] = object({{"id", str()},
                                 {"url", str()},
                                 {"lane", str()},
                                 {"state", ref("State")},
                                 {"created_at", str()},
                                 {"updated_at", str()},
                                 {"item_count", integer()},
                                 {"total_cents", integer()},
                                 {"currency", str()}});
  s["TotalsRow"] = object({{"period", str()},
                           {"lane", str()},
                           {"checkouts", integer()},
                           {"items", integer()},
                           {"total_cents", integer()},
                           {"currency", str()}});
  s["Lane"] = object({{"name", str()},
                      {"state", {{"type", "string"}, {"enum", {"idle", "busy", "needs_attention", "fault"}}}},
                      {"current_checkout", nullable(str())},
                      {"message", str()},
                      {"stream", str()}});
  s["Plugin"] =
      object({{"name", str()},
              {"kind",
               {{"type", "string"}, {"enum", {"grasp_planner", "barcode_reader", "robot_driver"}}}},
              {"version", str()},
              {"file", str()},
              {"loaded", boolean()},
              {"error", str()},
              // Where its calls run; null when no lane uses it.
              {"process", nullable({{"type", "string"}, {"enum", {"in_process", "isolated"}}})}});
  s["Health"] = object({{"status", {{"type", "string"}, {"enum", {"ok", "degraded"}}}},
                        {"version", str()},
                        {"ledger", object({{"ok", boolean()}, {"writable", boolean()}, {"message", str()}})},
                        {"lanes", object({{"configured", integer()}, {"in_service", integer()}})},
                        {"plugins_loaded", array(str())},
                        {"problems", array(str())},
                        {"degraded", array(str())}});
  s["StartBody"] = object({{"lane", str()}}, {"lane"});
  s["StartBody"]["additionalProperties"] = true;
  s["EventList"] = object({{"checkout_id", str()},
                           {"events", array(ref("Event"))},
                           {"next_after_seq", integer()},
                           {"more", boolean()}});
  s["Receipt"] = object({{"checkout_id", str()},
                         {"lane", str()},
                         {"state", ref("State")},
                         {"final", boolean()},
                         {"created_at", str()},
                         {"updated_at", str()},
                         {"lines", array(object({{"line", integer()},
                                                 {"name", str()},
                                                 {"gtin14", str()},
                                                 {"price_cents", nullable(integer())}}))},
                         {"total_cents", integer()},
                         {"currency", str()},
                         {"text", str()}});
  return s;
}

json json_content(json schema) { return {{"application/json", {{"schema", std::move(schema)}}}}; }

json problem(const char* description, std::vector<ProblemType> types) {
  std::string d = description;
  d += " Problem types:";
  for (ProblemType t : types) d += " " + problem_type_uri(t);
  return {{"description", d}, {"content", {{"application/problem+json", {{"schema", ref("Problem")}}}}}};
}

json ok(const char* description, json schema) {
  return {{"description", description}, {"content", json_content(std::move(schema))}};
}

json query(const char* name, const char* description, json schema = str()) {
  return {{"name", name}, {"in", "query"}, {"required", false}, {"description", description}, {"schema", schema}};
}

json path_param(const char* name) {
  return {{"name", name}, {"in", "path"}, {"required", true}, {"schema", str()}};
}

const json kFilterParams = json::array({query("lane", "only this lane"),
                                        query("since", "inclusive: YYYY-MM-DD or RFC 3339"),
                                        query("until", "exclusive: YYYY-MM-DD or RFC 3339"),
                                        query("limit", "1..1000, default 100", integer())});

json with(json params, std::initializer_list<json> more) {
  for (const json& m : more) params.push_back(m);
  return params;
}

using Key = std::pair<std::string, std::string>;  // method, pattern

std::map<Key, json> operations() {
  const json auth_errors = {{"401", problem("Missing or unknown token.", {ProblemType::unauthorized})},
                            {"403", problem("The token's role may not do this.", {ProblemType::forbidden})}};
  auto read_op = [&](const char* summary, json params, json responses) {
    json op = {{"summary", summary}, {"parameters", std::move(params)}, {"responses", std::move(responses)}};
    op["responses"].update(auth_errors);
    op["responses"]["400"] = problem("Bad parameter.", {ProblemType::malformed_request});
    return op;
  };
  auto open_op = [](const char* summary, json responses) {
    return json{{"summary", summary}, {"security", json::array()}, {"responses", std::move(responses)}};
  };
  const json not_found = problem("No such resource.", {ProblemType::not_found});
  const json ws = {{"101", {{"description", "Switching protocols: then one text message per Event (schema Event)"}}},
                   {"426", problem("Fetched without a WebSocket upgrade.", {ProblemType::upgrade_required})},
                   {"404", not_found}};

  std::map<Key, json> ops;
  ops[{"get", "/v1/health"}] = open_op(
      "Liveness: version, ledger state, loaded plugins",
      {{"200", ok("Healthy.", ref("Health"))}, {"503", ok("Ledger not usable.", ref("Health"))}});
  ops[{"get", "/metrics"}] = open_op(
      "Prometheus metrics", {{"200", {{"description", "Text format 0.0.4"}, {"content", {{"text/plain", json::object()}}}}}});
  ops[{"get", "/openapi.json"}] = open_op("This document", {{"200", ok("OpenAPI 3.1", {{"type", "object"}})}});

  json start = read_op(
      "Start a checkout on a lane",
      json::array({{{"name", "Idempotency-Key"},
                    {"in", "header"},
                    {"required", true},
                    {"description", "Same key + same body replays the first answer; other body 422; in progress 409"},
                    {"schema", str()}}}),
      {{"202",
        {{"description", "Accepted; Location names the checkout. Idempotent-Replayed: true on a replay."},
         {"content", json_content(ref("Checkout"))}}},
       {"404", problem("No such lane.", {ProblemType::not_found})},
       {"409", problem("Lane busy, or the same key in progress.",
                       {ProblemType::lane_busy, ProblemType::idempotency_key_in_flight})},
       {"413", problem("Body too large.", {ProblemType::body_too_large})},
       {"415", problem("Body not JSON.", {ProblemType::unsupported_media_type})},
       {"422", problem("Key reused with another body.", {ProblemType::idempotency_key_mismatch})}});
  start["responses"]["400"] =
      problem("Missing key, bad JSON, or no lane.",
              {ProblemType::missing_idempotency_key, ProblemType::malformed_request, ProblemType::invalid_request});
  start["requestBody"] = {{"required", true}, {"content", json_content(ref("StartBody"))}};
  ops[{"post", "/v1/checkouts"}] = start;

  ops[{"get", "/v1/checkouts"}] = read_op(
      "List checkouts, newest first",
      with(kFilterParams, {query("state", "only this state", ref("State"))}),
      {{"200", ok("Checkouts.", object({{"checkouts", array(ref("CheckoutSummary"))}}))}});
  ops[{"get", "/v1/checkouts/{id}"}] =
      read_op("A checkout: state, items, failures, totals, artifacts", json::array({path_param("id")}),
              {{"200", ok("The checkout.", ref("Checkout"))}, {"404", not_found}});
  ops[{"post", "/v1/checkouts/{id}:cancel"}] = read_op(
      "Request a cancel (state canceling until the robot is safe)", json::array({path_param("id")}),
      {{"202", ok("Cancel requested.", ref("Checkout"))},
       {"404", not_found},
       {"409", problem("Already finished.", {ProblemType::checkout_final})}});
  ops[{"post", "/v1/checkouts/{id}:resume"}] = read_op(
      "Resume a checkout that needed a person (operator role)", json::array({path_param("id")}),
      {{"202", ok("Resumed.", ref("Checkout"))},
       {"404", not_found},
       {"409", problem("Not in needs_attention.", {ProblemType::checkout_not_waiting})}});
  ops[{"get", "/v1/checkouts/{id}/events"}] =
      read_op("Durable events after a seq", json::array({path_param("id"), query("after_seq", "default 0", integer()),
                                                         query("limit", "1..1000, default 100", integer())}),
              {{"200", ok("Events in seq order.", ref("EventList"))}, {"404", not_found}});
  ops[{"get", "/v1/checkouts/{id}/receipt"}] = read_op(
      "Receipt of a checkout",
      json::array({path_param("id"), query("format", "json (default) or text", {{"type", "string"}, {"enum", {"json", "text"}}})}),
      {{"200",
        {{"description", "The receipt."},
         {"content", {{"application/json", {{"schema", ref("Receipt")}}}, {"text/plain", json::object()}}}}},
       {"404", not_found}});
  ops[{"get", "/v1/checkouts/{id}/artifacts/{name}"}] = read_op(
      "An artifact: grasp overlay or barcode crop (PNG)", json::array({path_param("id"), path_param("name")}),
      {{"200", {{"description", "The image."}, {"content", {{"image/png", json::object()}}}}}, {"404", not_found}});
  ops[{"get", "/v1/checkouts/{id}/stream"}] = read_op(
      "WebSocket: live events of a checkout, resumable; closes (1000) after the terminal event",
      json::array({path_param("id"), query("after_seq", "resume after this seq", integer()),
                   query("access_token", "the bearer token, for clients that cannot set headers")}),
      ws);
  ops[{"get", "/v1/lanes/{lane}/stream"}] = read_op(
      "WebSocket: live events of every checkout on a lane (replays the active one first)",
      json::array({path_param("lane"), query("after_seq", "resume the replayed checkout after this seq", integer()),
                   query("checkout_id", "replay this checkout instead of the active one"),
                   query("access_token", "the bearer token, for clients that cannot set headers")}),
      ws);
  ops[{"get", "/v1/ledger/items"}] =
      read_op("Line items, newest first", with(kFilterParams, {query("checkout_id", "only this checkout")}),
              {{"200", ok("Items.", object({{"items", array(ref("LineItem"))}}))}});
  ops[{"get", "/v1/ledger/failures"}] = read_op(
      "Failures, newest first",
      with(kFilterParams, {query("checkout_id", "only this checkout"),
                           query("needs_person", "true: only those needing a person", boolean())}),
      {{"200", ok("Failures.", object({{"failures", array(ref("Failure"))}}))}});
  ops[{"get", "/v1/ledger/totals"}] = read_op(
      "Totals per UTC day and lane", with(kFilterParams, {query("by", "day (the only bucket)", {{"type", "string"}, {"enum", {"day"}}})}),
      {{"200", ok("Totals.", object({{"by", str()}, {"rows", array(ref("TotalsRow"))}}))}});
  ops[{"get", "/v1/lanes"}] =
      read_op("Lanes and their state", json::array(), {{"200", ok("Lanes.", object({{"lanes", array(ref("Lane"))}}))}});
  ops[{"get", "/v1/plugins"}] = read_op("Plugins found, loaded or not", json::array(),
                                        {{"200", ok("Plugins.", object({{"plugins", array(ref("Plugin"))}}))}});
  // The ledger GETs carry a strong ETag and answer a current If-None-Match with 304.
  for (const char* path :
       {"/v1/checkouts", "/v1/checkouts/{id}", "/v1/ledger/items", "/v1/ledger/failures", "/v1/ledger/totals"}) {
    json& op = ops[{"get", path}];
    op["parameters"].push_back({{"name", "If-None-Match"},
                                {"in", "header"},
                                {"required", false},
                                {"description", "ETags the client holds (or *): 304 while one is current"},
                                {"schema", str()}});
    op["responses"]["304"] = {{"description", "Not Modified: the client's copy (its ETag) is current; no body."}};
  }
  for (auto& [key, op] : ops) {
    if (!op.contains("security")) {
      op["responses"]["503"] = problem("Backend part not available.", {ProblemType::unavailable});
      op["responses"]["500"] = problem("Server failure.", {ProblemType::internal_error});
    }
  }
  return ops;
}

}  // namespace

json openapi_document(const Router& router) {
  static const std::map<Key, json> ops = operations();
  json paths = json::object();
  for (const Route& r : router.routes()) {
    std::string method(beast_http::to_string(r.method));
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    auto it = ops.find({method, r.pattern});
    if (it == ops.end()) throw std::logic_error("openapi: route " + method + " " + r.pattern + " is not described");
    paths[r.pattern][method] = it->second;
  }
  return {{"openapi", "3.1.0"},
          {"info",
           {{"title", "checkoutd API"},
            {"version", "1"},
            {"description", "Robot checkout lane server. Errors are application/problem+json (RFC 9457)."}}},
          {"security", json::array({{{"bearer", json::array()}}})},
          {"paths", std::move(paths)},
          {"components",
           {{"schemas", schemas()},
            {"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}}}}};
}

}  // namespace checkout::http
