#include "http/api_routes.h"

#include <cstdio>
#include <mutex>
#include <regex>
#include <set>

#include "http/json_codec.h"
#include "http/openapi.h"
#include "http/response_cache.h"
#include "http/server_context.h"

namespace checkout::http {
namespace {

using nlohmann::json;
using beast_http::status;
using beast_http::verb;

const std::set<std::string> kStates = {"accepted",  "executing", "needs_attention", "canceling",
                                       "completed", "canceled",  "aborted"};

Response json_response(status s, const json& body, const Request& req) {
  Response res{s, req.version()};
  res.set(beast_http::field::content_type, "application/json");
  res.set(beast_http::field::cache_control, "no-store");
  res.body() = dump(body);
  return res;
}

[[noreturn]] void not_found(const std::string& what) { throw ProblemError(ProblemType::not_found, what); }

std::size_t parse_limit(const RequestContext& ctx, std::size_t max) {
  auto v = ctx.query("limit");
  if (!v) return 100;
  const std::int64_t n = parse_count("limit", *v);
  if (n < 1 || static_cast<std::size_t>(n) > max)
    throw ProblemError(ProblemType::malformed_request, "limit must be 1.." + std::to_string(max));
  return static_cast<std::size_t>(n);
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

unsigned days_in_month(int y, unsigned m) {
  static constexpr unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

// A since/until value as the ledger stores times (UTC, "YYYY-MM-DDTHH:MM:SS.mmmZ"),
// so that the ledger's text comparison is a time comparison whatever offset the
// client wrote. Impossible dates and times are refused.
std::optional<std::string> parse_time(const RequestContext& ctx, const char* name) {
  auto v = ctx.query(name);
  if (!v) return std::nullopt;
  static const std::regex re(
      R"((\d{4})-(\d{2})-(\d{2})(?:T(\d{2}):(\d{2})(?::(\d{2})(?:\.(\d{1,9}))?)?(Z|([+-])(\d{2}):(\d{2}))?)?)");
  std::smatch m;
  auto bad = [&](const std::string& why) {
    return ProblemError(ProblemType::malformed_request,
                        std::string(name) + " must be YYYY-MM-DD or an RFC 3339 time, got '" + *v + "'" + why);
  };
  if (!std::regex_match(*v, m, re)) throw bad("");
  auto num = [&](int i) { return m[i].matched ? std::stoi(m[i].str()) : 0; };
  const int year = num(1), month = num(2), day = num(3), hour = num(4), minute = num(5), second = num(6);
  if (month < 1 || month > 12) throw bad(": no month " + std::to_string(month));
  if (day < 1 || static_cast<unsigned>(day) > days_in_month(year, static_cast<unsigned>(month)))
    throw bad(": no day " + std::to_string(day) + " in that month");
  if (hour > 23 || minute > 59 || second > 59) throw bad(": time of day out of range");
  int offset_min = 0;
  if (m[9].matched) {
    const int oh = num(10), om = num(11);
    if (oh > 23 || om > 59) throw bad(": UTC offset out of range");
    offset_min = (m[9].str() == "-" ? -1 : 1) * (oh * 60 + om);
  }
  int millis = 0;
  if (m[7].matched) millis = std::stoi((m[7].str() + "00").substr(0, 3));
  std::int64_t t = days_from_civil(year, static_cast<unsigned>(month), static_cast<unsigned>(day)) * 86400 +
                   hour * 3600 + minute * 60 + second - offset_min * 60;
  std::int64_t days = t >= 0 ? t / 86400 : (t - 86399) / 86400;
  std::int64_t secs = t - days * 86400;
  // Back to a civil date (the inverse of days_from_civil).
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(days - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned mo = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = static_cast<std::int64_t>(yoe) + era * 400 + (mo <= 2);
  if (y < 0 || y > 9999) throw bad(": year out of range");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02d.%03dZ", static_cast<int>(y), mo, d,
                static_cast<int>(secs / 3600), static_cast<int>(secs / 60 % 60), static_cast<int>(secs % 60), millis);
  return std::string(buf);
}

QueryFilter parse_filter(const RequestContext& ctx) {
  QueryFilter f;
  f.lane = ctx.query("lane");
  f.checkout_id = ctx.query("checkout_id");
  f.since = parse_time(ctx, "since");
  f.until = parse_time(ctx, "until");
  if (auto s = ctx.query("state")) {
    if (!kStates.contains(*s)) throw ProblemError(ProblemType::malformed_request, "unknown state '" + *s + "'");
    f.state = s;
  }
  if (auto np = ctx.query("needs_person")) {
    if (*np != "true" && *np != "false")
      throw ProblemError(ProblemType::malformed_request, "needs_person must be true or false");
    f.needs_person = *np == "true";
  }
  f.limit = parse_limit(ctx, 1000);
  return f;
}

json parse_json_body(const Request& req, std::size_t max_depth) {
  const auto type = req[beast_http::field::content_type];
  if (!req.body().empty() && !type.starts_with("application/json"))
    throw ProblemError(ProblemType::unsupported_media_type, "the body must be application/json");
  if (req.body().empty()) return json::object();
  // Stops at the first too-deep value: a 100,000-deep body would otherwise overflow
  // the stack of whatever prints or stores it, and SQLite's json_valid refuses
  // depths over 1000 anyway.
  const json::parser_callback_t depth_check = [max_depth](int depth, json::parse_event_t, json&) {
    if (depth > 0 && static_cast<std::size_t>(depth) > max_depth)
      throw ProblemError(ProblemType::malformed_request,
                         "body nests arrays and objects deeper than " + std::to_string(max_depth) + " levels");
    return true;
  };
  try {
    return json::parse(req.body(), depth_check);
  } catch (const json::exception& e) {
    throw ProblemError(ProblemType::malformed_request, std::string("body is not valid JSON: ") + e.what());
  }
}

// If-None-Match (RFC 9110 13.1.2): "*" or a list of tags, compared weakly.
bool none_match_hits(const Request& req, const std::string& tag) {
  const auto it = req.find(beast_http::field::if_none_match);
  if (it == req.end()) return false;
  const std::string_view v(it->value().data(), it->value().size());
  const std::size_t first = v.find_first_not_of(" \t");
  if (first != std::string_view::npos && v.substr(first) == "*") return true;
  std::size_t at = 0;
  while ((at = v.find('"', at)) != std::string_view::npos) {
    const std::size_t end = v.find('"', at + 1);
    if (end == std::string_view::npos) return false;
    if (v.substr(at, end - at + 1) == tag) return true;
    at = end + 1;
  }
  return false;
}

// A GET of ledger data (a checkout, the ledger lists): polled by every POS,
// operator page and report, so the body is made once per state of the ledger
// (while the backend's data version stays, identical requests share it), carries
// an ETag, and is 304 Not Modified, without a body, for a client that has it.
Response ledger_response(ServerContext& s, ResponseCache& cache, const Request& req,
                         const std::function<json()>& make) {
  const std::optional<std::uint64_t> version = s.backend->data_version();  // before the data: see ResponseCache
  const std::string target(req.target());
  std::shared_ptr<const TaggedBody> tagged = version ? cache.get(target, *version) : nullptr;
  if (!tagged) {
    std::string body = dump(make());
    tagged = version ? cache.put(target, *version, std::move(body))
                     : std::make_shared<const TaggedBody>(TaggedBody{body, entity_tag(body)});
  }
  const bool unchanged = none_match_hits(req, tagged->etag);
  Response res{unchanged ? status::not_modified : status::ok, req.version()};
  res.set(beast_http::field::etag, tagged->etag);
  // Sales data: no shared caches; a client may keep it but must revalidate.
  res.set(beast_http::field::cache_control, "private, no-cache");
  if (!unchanged) {
    res.set(beast_http::field::content_type, "application/json");
    res.body() = tagged->body;
  }
  return res;
}

Checkout require_checkout(ServerContext& s, const std::string& id) {
  auto c = s.backend->get_checkout(id);
  if (!c) not_found("no checkout " + id);
  return *c;
}

// Requests currently being processed per (token, key): a duplicate arriving
// meanwhile is a 409, whatever the backend would say.
class InFlightKeys {
 public:
  bool enter(const std::string& k) {
    std::lock_guard lock(mutex_);
    return keys_.insert(k).second;
  }
  void leave(const std::string& k) {
    std::lock_guard lock(mutex_);
    keys_.erase(k);
  }

 private:
  std::mutex mutex_;
  std::set<std::string> keys_;
};

Response start_checkout(ServerContext& s, InFlightKeys& in_flight, RequestContext& ctx) {
  const Request& req = ctx.request;
  const std::string key(req["Idempotency-Key"]);
  if (key.empty())
    throw ProblemError(ProblemType::missing_idempotency_key, "POST /v1/checkouts needs an Idempotency-Key header");
  if (key.size() > 255) throw ProblemError(ProblemType::malformed_request, "Idempotency-Key longer than 255 characters");
  json body = parse_json_body(req, s.config.limits.json_depth);
  if (!body.is_object()) throw ProblemError(ProblemType::invalid_request, "the body must be a JSON object");
  auto lane = body.find("lane");
  if (lane == body.end() || !lane->is_string() || lane->get<std::string>().empty())
    throw ProblemError(ProblemType::invalid_request, "the body needs \"lane\": a lane name (see GET /v1/lanes)");

  const std::string scoped = ctx.principal->name + '\n' + key;
  if (!in_flight.enter(scoped))
    throw ProblemError(ProblemType::idempotency_key_in_flight, "a request with this Idempotency-Key is in progress");
  StartResult r;
  try {
    r = s.backend->start_checkout(StartRequest{lane->get<std::string>(), body, key, ctx.principal->name});
  } catch (...) {
    in_flight.leave(scoped);
    throw;
  }
  in_flight.leave(scoped);

  using O = StartResult::Outcome;
  switch (r.outcome) {
    case O::created:
    case O::replayed: {
      if (!r.checkout) throw std::runtime_error("backend returned no checkout for a started checkout");
      Response res = json_response(status::accepted, to_json(*r.checkout), req);
      res.set(beast_http::field::location, checkout_url(r.checkout->id));
      if (r.outcome == O::replayed) res.set("Idempotent-Replayed", "true");
      return res;
    }
    case O::key_mismatch:
      throw ProblemError(ProblemType::idempotency_key_mismatch,
                         r.message.empty() ? "this Idempotency-Key was used with another body" : r.message);
    case O::key_in_flight:
      throw ProblemError(ProblemType::idempotency_key_in_flight,
                         r.message.empty() ? "a request with this Idempotency-Key is in progress" : r.message);
    case O::lane_busy: {
      Problem p{ProblemType::lane_busy, r.message.empty() ? "lane " + lane->get<std::string>() + " is busy" : r.message,
                json::object()};
      if (r.checkout) p.extra["checkout_id"] = r.checkout->id;
      throw ProblemError(std::move(p));
    }
    case O::unknown_lane:
      not_found(r.message.empty() ? "no lane " + lane->get<std::string>() : r.message);
  }
  throw std::logic_error("unhandled start outcome");
}

Response cancel_checkout(ServerContext& s, RequestContext& ctx) {
  const std::string& id = ctx.param("id");
  CancelResult r = s.backend->cancel_checkout(id, ctx.principal->name);
  switch (r.outcome) {
    case CancelResult::Outcome::accepted: {
      if (!r.checkout) throw std::runtime_error("backend returned no checkout for an accepted cancel");
      Response res = json_response(status::accepted, to_json(*r.checkout), ctx.request);
      res.set(beast_http::field::location, checkout_url(id));
      return res;
    }
    case CancelResult::Outcome::already_final: {
      Problem p{ProblemType::checkout_final, "checkout " + id + " has already finished", json::object()};
      if (r.checkout) p.extra["state"] = r.checkout->state;
      throw ProblemError(std::move(p));
    }
    case CancelResult::Outcome::not_found: not_found("no checkout " + id);
  }
  throw std::logic_error("unhandled cancel outcome");
}

Response resume_checkout(ServerContext& s, RequestContext& ctx) {
  const std::string& id = ctx.param("id");
  ResumeResult r = s.backend->resume_checkout(id, ctx.principal->name);
  switch (r.outcome) {
    case ResumeResult::Outcome::accepted: {
      if (!r.checkout) throw std::runtime_error("backend returned no checkout for an accepted resume");
      return json_response(status::accepted, to_json(*r.checkout), ctx.request);
    }
    case ResumeResult::Outcome::not_waiting: {
      Problem p{ProblemType::checkout_not_waiting, "checkout " + id + " is not in needs_attention", json::object()};
      if (r.checkout) p.extra["state"] = r.checkout->state;
      throw ProblemError(std::move(p));
    }
    case ResumeResult::Outcome::not_found: not_found("no checkout " + id);
  }
  throw std::logic_error("unhandled resume outcome");
}

Response list_events(ServerContext& s, RequestContext& ctx) {
  const std::string& id = ctx.param("id");
  const std::int64_t after = ctx.query("after_seq") ? parse_count("after_seq", *ctx.query("after_seq")) : 0;
  const std::size_t limit = parse_limit(ctx, 1000);
  auto events = s.backend->events(id, after, limit);
  if (!events) not_found("no checkout " + id);
  json list = json::array();
  std::int64_t last = after;
  for (const Event& e : *events) {
    list.push_back(to_json(e));
    last = e.seq;
  }
  return json_response(status::ok,
                       {{"checkout_id", id}, {"events", std::move(list)}, {"next_after_seq", last},
                        {"more", events->size() >= limit}},
                       ctx.request);
}

std::string money(std::int64_t cents) {
  const bool neg = cents < 0;
  const std::int64_t a = neg ? -cents : cents;
  std::string frac = std::to_string(a % 100);
  if (frac.size() < 2) frac.insert(frac.begin(), '0');
  return (neg ? "-" : "") + std::to_string(a / 100) + "." + frac;
}

Response receipt(ServerContext& s, RequestContext& ctx) {
  const Checkout c = require_checkout(s, ctx.param("id"));
  json lines = json::array();
  std::string text = "checkout " + c.id + "  lane " + c.lane + "  " + c.created_at + "\n";
  for (const LineItem& i : c.items) {
    if (i.voided) continue;
    lines.push_back({{"line", i.line},
                     {"name", i.name},
                     {"gtin14", i.gtin14},
                     {"price_cents", i.price_cents ? json(*i.price_cents) : json(nullptr)}});
    const std::string label = i.name.empty() ? (i.gtin14.empty() ? i.raw_text : i.gtin14) : i.name;
    text += std::to_string(i.line) + "  " + label + "  " + (i.price_cents ? money(*i.price_cents) : "no price") + "\n";
  }
  text += "total " + money(c.total_cents) + " " + c.currency + "  (" + c.state + ")\n";
  const auto fmt = ctx.query("format");
  if (fmt && *fmt != "json" && *fmt != "text")
    throw ProblemError(ProblemType::malformed_request, "format must be json or text");
  if (fmt == "text") {
    Response res{status::ok, ctx.request.version()};
    res.set(beast_http::field::content_type, "text/plain; charset=utf-8");
    res.body() = text;
    return res;
  }
  return json_response(status::ok,
                       {{"checkout_id", c.id},
                        {"lane", c.lane},
                        {"state", c.state},
                        {"final", c.state == "completed" || c.state == "canceled" || c.state == "aborted"},
                        {"created_at", c.created_at},
                        {"updated_at", c.updated_at},
                        {"lines", std::move(lines)},
                        {"total_cents", c.total_cents},
                        {"currency", c.currency},
                        {"text", text}},
                       ctx.request);
}

template <class T>
json array_of(const std::vector<T>& rows) {
  json a = json::array();
  for (const T& r : rows) a.push_back(to_json(r));
  return a;
}

}  // namespace

std::int64_t parse_count(const std::string& name, const std::string& value) {
  if (value.empty() || value.size() > 18 || value.find_first_not_of("0123456789") != std::string::npos)
    throw ProblemError(ProblemType::malformed_request, name + " must be a non-negative integer, got '" + value + "'");
  return std::stoll(value);
}

void add_api_routes(Router& r, ServerContext& s) {
  auto in_flight = std::make_shared<InFlightKeys>();
  // 64 bodies of up to a few hundred KB (a 1000-item ledger page): bounded memory.
  auto cache = std::make_shared<ResponseCache>(64);

  r.add(verb::get, "/v1/health", Access::open, [&s](RequestContext& ctx) {
    const Health h = s.backend->health();
    const bool ok = h.ledger_ok && h.problems.empty();
    return json_response(ok ? status::ok : status::service_unavailable, to_json(h), ctx.request);
  });
  r.add(verb::get, "/metrics", Access::open, [&s](RequestContext& ctx) {
    std::string text = s.metrics.render();
    try {
      text += s.backend->metrics_text();
    } catch (const BackendUnavailable&) {
      // Server metrics alone are still worth scraping.
    }
    Response res{status::ok, ctx.request.version()};
    res.set(beast_http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    res.body() = std::move(text);
    return res;
  });
  r.add(verb::get, "/openapi.json", Access::open, [&r](RequestContext& ctx) {
    return json_response(status::ok, openapi_document(r), ctx.request);
  });

  r.add(verb::post, "/v1/checkouts", Access::write,
        [&s, in_flight](RequestContext& ctx) { return start_checkout(s, *in_flight, ctx); });
  r.add(verb::get, "/v1/checkouts", Access::read, [&s, cache](RequestContext& ctx) {
    return ledger_response(s, *cache, ctx.request, [&] {
      return json{{"checkouts", array_of(s.backend->list_checkouts(parse_filter(ctx)))}};
    });
  });
  r.add(verb::get, "/v1/checkouts/{id}", Access::read, [&s, cache](RequestContext& ctx) {
    return ledger_response(s, *cache, ctx.request, [&] { return to_json(require_checkout(s, ctx.param("id"))); });
  });
  r.add(verb::post, "/v1/checkouts/{id}:cancel", Access::write,
        [&s](RequestContext& ctx) { return cancel_checkout(s, ctx); });
  r.add(verb::post, "/v1/checkouts/{id}:resume", Access::operate,
        [&s](RequestContext& ctx) { return resume_checkout(s, ctx); });
  r.add(verb::get, "/v1/checkouts/{id}/events", Access::read,
        [&s](RequestContext& ctx) { return list_events(s, ctx); });
  r.add(verb::get, "/v1/checkouts/{id}/receipt", Access::read, [&s](RequestContext& ctx) { return receipt(s, ctx); });
  r.add(verb::get, "/v1/checkouts/{id}/artifacts/{name}", Access::read, [&s](RequestContext& ctx) {
    auto a = s.backend->artifact(ctx.param("id"), ctx.param("name"));
    if (!a) not_found("no artifact " + ctx.param("name") + " in checkout " + ctx.param("id"));
    Response res{status::ok, ctx.request.version()};
    res.set(beast_http::field::content_type, a->content_type);
    // Artifacts are written once and never change.
    res.set(beast_http::field::cache_control, "private, max-age=31536000, immutable");
    res.body() = std::move(a->bytes);
    return res;
  });
  const auto upgrade_only = [](RequestContext& ctx) -> Response {
    Response res = make_problem_response(
        {ProblemType::upgrade_required, "this is a WebSocket stream: connect with Upgrade: websocket", {}},
        ctx.request.version(), true, ctx.target.path);
    res.set(beast_http::field::upgrade, "websocket");
    res.set(beast_http::field::connection, "Upgrade");
    return res;
  };
  r.add(verb::get, "/v1/checkouts/{id}/stream", Access::read, upgrade_only);
  r.add(verb::get, "/v1/lanes/{lane}/stream", Access::read, upgrade_only);

  r.add(verb::get, "/v1/ledger/items", Access::read, [&s, cache](RequestContext& ctx) {
    return ledger_response(s, *cache, ctx.request, [&] {
      return json{{"items", array_of(s.backend->ledger_items(parse_filter(ctx)))}};
    });
  });
  r.add(verb::get, "/v1/ledger/failures", Access::read, [&s, cache](RequestContext& ctx) {
    return ledger_response(s, *cache, ctx.request, [&] {
      return json{{"failures", array_of(s.backend->ledger_failures(parse_filter(ctx)))}};
    });
  });
  r.add(verb::get, "/v1/ledger/totals", Access::read, [&s, cache](RequestContext& ctx) {
    const std::string by = ctx.query("by").value_or("day");
    if (by != "day") throw ProblemError(ProblemType::malformed_request, "by must be day, got '" + by + "'");
    return ledger_response(s, *cache, ctx.request, [&] {
      return json{{"by", by}, {"rows", array_of(s.backend->ledger_totals_by_day(parse_filter(ctx)))}};
    });
  });
  r.add(verb::get, "/v1/lanes", Access::read, [&s](RequestContext& ctx) {
    return json_response(status::ok, {{"lanes", array_of(s.backend->lanes())}}, ctx.request);
  });
  r.add(verb::get, "/v1/plugins", Access::read, [&s](RequestContext& ctx) {
    return json_response(status::ok, {{"plugins", array_of(s.backend->plugins())}}, ctx.request);
  });
}

}  // namespace checkout::http
