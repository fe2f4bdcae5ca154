#include "http/json_codec.h"

namespace checkout::http {

using nlohmann::json;

std::string percent_encode(const std::string& in) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  out.reserve(in.size());
  for (unsigned char c : in) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

std::string checkout_url(const std::string& id) { return "/v1/checkouts/" + percent_encode(id); }

std::string artifact_url(const std::string& checkout_id, const std::string& name) {
  return checkout_url(checkout_id) + "/artifacts/" + percent_encode(name);
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json to_json(const Event& e) {
  json j = {{"checkout_id", e.checkout_id}, {"lane", e.lane},  {"seq", e.seq},
            {"type", e.type},               {"time", e.time},  {"terminal", e.terminal},
            {"payload", e.payload}};
  if (e.payload.is_object()) {
    auto it = e.payload.find("artifact");
    if (it != e.payload.end() && it->is_string()) j["artifact_url"] = artifact_url(e.checkout_id, it->get<std::string>());
  }
  return j;
}

std::string event_message(const Event& e) { return dump(to_json(e)); }

json to_json(const LineItem& i) {
  return {{"line", i.line},
          {"checkout_id", i.checkout_id},
          {"lane", i.lane},
          {"gtin14", i.gtin14},
          {"symbology", i.symbology},
          {"raw_text", i.raw_text},
          {"name", i.name},
          {"price_cents", i.price_cents ? json(*i.price_cents) : json(nullptr)},
          {"currency", i.currency},
          {"time", i.time},
          {"event_seq", i.event_seq},
          {"voided", i.voided}};
}

json to_json(const Failure& f) {
  return {{"checkout_id", f.checkout_id}, {"lane", f.lane},   {"kind", f.kind},
          {"message", f.message},         {"needs_person", f.needs_person},
          {"time", f.time},               {"event_seq", f.event_seq}};
}

json to_json(const Checkout& c) {
  json items = json::array(), failures = json::array(), artifacts = json::array();
  std::int64_t count = 0;
  for (const LineItem& i : c.items) {
    items.push_back(to_json(i));
    if (!i.voided) ++count;
  }
  for (const Failure& f : c.failures) failures.push_back(to_json(f));
  for (const ArtifactInfo& a : c.artifacts) {
    artifacts.push_back({{"name", a.name},
                         {"kind", a.kind},
                         {"content_type", a.content_type},
                         {"event_seq", a.event_seq},
                         {"url", artifact_url(c.id, a.name)}});
  }
  return {{"id", c.id},
          {"url", checkout_url(c.id)},
          {"lane", c.lane},
          {"state", c.state},
          {"reason", c.reason},
          {"created_at", c.created_at},
          {"updated_at", c.updated_at},
          {"last_seq", c.last_seq},
          {"items", std::move(items)},
          {"failures", std::move(failures)},
          {"artifacts", std::move(artifacts)},
          {"totals", {{"items", count}, {"total_cents", c.total_cents}, {"currency", c.currency}}},
          {"request", c.request},
          {"started_by", c.started_by},
          {"links",
           {{"events", checkout_url(c.id) + "/events"},
            {"stream", checkout_url(c.id) + "/stream"},
            {"receipt", checkout_url(c.id) + "/receipt"},
            {"cancel", checkout_url(c.id) + ":cancel"},
            {"resume", checkout_url(c.id) + ":resume"}}}};
}

json to_json(const CheckoutSummary& c) {
  return {{"id", c.id},
          {"url", checkout_url(c.id)},
          {"lane", c.lane},
          {"state", c.state},
          {"created_at", c.created_at},
          {"updated_at", c.updated_at},
          {"item_count", c.item_count},
          {"total_cents", c.total_cents},
          {"currency", c.currency}};
}

json to_json(const TotalsRow& t) {
  return {{"period", t.period},     {"lane", t.lane},         {"checkouts", t.checkouts},
          {"items", t.items},       {"total_cents", t.total_cents}, {"currency", t.currency}};
}

json to_json(const Lane& l) {
  return {{"name", l.name},
          {"state", l.state},
          {"current_checkout", l.current_checkout ? json(*l.current_checkout) : json(nullptr)},
          {"message", l.message},
          {"stream", "/v1/lanes/" + percent_encode(l.name) + "/stream"}};
}

json to_json(const PluginInfo& p) {
  return {{"name", p.name},
          {"kind", p.kind},
          {"version", p.version},
          {"file", p.file},
          {"loaded", p.loaded},
          {"error", p.error},
          {"process", p.process.empty() ? json(nullptr) : json(p.process)}};
}

json to_json(const Health& h) {
  return {{"status", h.ledger_ok && h.problems.empty() && h.degraded.empty() ? "ok" : "degraded"},
          {"version", h.version},
          {"ledger", {{"ok", h.ledger_ok}, {"writable", h.ledger_writable}, {"message", h.ledger_message}}},
          {"lanes", {{"configured", h.lanes}, {"in_service", h.lanes_in_service}}},
          {"plugins_loaded", h.plugins_loaded},
          {"problems", h.problems},
          {"degraded", h.degraded}};
}

}  // namespace checkout::http
