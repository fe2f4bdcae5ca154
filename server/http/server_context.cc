#include "http/server_context.h"

#include <iostream>

#include "http/api_routes.h"
#include "http/json_codec.h"

namespace checkout::http {
namespace {

void check_config(const ServerConfig& c) {
  auto require = [](bool ok, const char* field) {
    if (!ok) throw std::invalid_argument(std::string("server config: ") + field + " must be > 0");
  };
  const Limits& l = c.limits;
  require(l.body_bytes > 0, "limits.body_bytes");
  require(l.header_bytes > 0, "limits.header_bytes");
  require(l.websocket_message_bytes > 0, "limits.websocket_message_bytes");
  require(l.websocket_queue_events > 0, "limits.websocket_queue_events");
  require(l.max_connections > 0, "limits.max_connections");
  require(l.max_connections_per_client > 0, "limits.max_connections_per_client");
  require(l.json_depth > 0, "limits.json_depth");
  require(l.pipeline_depth > 0, "limits.pipeline_depth");
  require(l.idle_timeout.count() > 0, "limits.idle_timeout");
  require(l.write_timeout.count() > 0, "limits.write_timeout");
  require(l.websocket_idle_timeout.count() > 0, "limits.websocket_idle_timeout");
  require(c.handler_threads > 0, "handler_threads");
}

const ServerConfig& checked(const ServerConfig& c) {
  check_config(c);
  return c;
}

}  // namespace

ServerContext::ServerContext(boost::asio::io_context& io, ServerConfig cfg, std::shared_ptr<ApiBackend> be)
    : ioc(io),
      config(std::move(cfg)),
      backend(std::move(be)),
      auth(checked(config).tokens),
      pool(config.handler_threads) {
  if (!backend) throw std::invalid_argument("server: backend is null");
  if (!config.web_root.empty()) static_files_.emplace(config.web_root);
  add_api_routes(router, *this);
}

void ServerContext::log(LogLevel level, const std::string& message) const {
  if (config.log) {
    config.log(level, message);
    return;
  }
  if (level == LogLevel::warning || level == LogLevel::error) {
    std::cerr << (level == LogLevel::error ? "error" : "warning") << " http: " << message << '\n';
  }
}

std::shared_ptr<const std::string> ServerContext::event_text(const Event& e) {
  constexpr std::size_t kCached = 512;
  std::pair<std::string, std::int64_t> key{e.checkout_id, e.seq};
  {
    std::lock_guard lock(texts_mutex_);
    auto it = texts_.find(key);
    if (it != texts_.end()) return it->second;
  }
  auto text = std::make_shared<const std::string>(event_message(e));
  std::lock_guard lock(texts_mutex_);
  auto [it, inserted] = texts_.emplace(key, text);
  if (inserted) {
    texts_order_.push_back(std::move(key));
    if (texts_order_.size() > kCached) {
      texts_.erase(texts_order_.front());
      texts_order_.pop_front();
    }
  }
  return it->second;
}

void ServerContext::finish(Response& res, const Request& request) const {
  res.version(request.version());
  res.set(beast_http::field::server, config.server_name);
  // A response to a request we are closing on, or during shutdown, says so.
  const bool keep = request.keep_alive() && res.keep_alive() && !stopping.load();
  res.keep_alive(keep);
  if (request.method() == beast_http::verb::head) {
    const std::size_t n = res.body().size();
    res.body().clear();
    res.content_length(n);
  } else {
    res.prepare_payload();
  }
}

Response ServerContext::dispatch(const Request& request, std::string* route_label) {
  const Target target = parse_target(to_std(request.target()));
  const beast_http::verb method =
      request.method() == beast_http::verb::head ? beast_http::verb::get : request.method();
  Router::Match m = router.match(method, target.path);
  if (!m.route) {
    if (!m.allowed.empty()) {
      std::string allow;
      for (beast_http::verb v : m.allowed) {
        if (!allow.empty()) allow += ", ";
        allow += std::string(beast_http::to_string(v));
      }
      Response res = make_problem_response(
          {ProblemType::method_not_allowed, std::string(request.method_string()) + " is not allowed on " + target.path,
           {}},
          request.version(), true, target.path);
      res.set(beast_http::field::allow, allow);
      return res;
    }
    if (static_files_ && method == beast_http::verb::get && !target.path.starts_with("/v1/")) {
      if (auto file = static_files_->get(target.path)) {
        *route_label = "static";
        Response res{beast_http::status::ok, request.version()};
        res.set(beast_http::field::content_type, file->content_type);
        res.set(beast_http::field::cache_control, "no-cache");
        res.body() = std::move(file->bytes);
        return res;
      }
    }
    throw ProblemError(ProblemType::not_found, "no resource at " + target.path);
  }
  *route_label = m.route->pattern;
  RequestContext ctx{request, target, std::move(m.params), std::nullopt};
  if (m.route->access != Access::open) {
    ctx.principal = auth.authenticate_header(to_std(request[beast_http::field::authorization]));
    if (!ctx.principal) {
      Response res = make_problem_response(
          {ProblemType::unauthorized,
           request[beast_http::field::authorization].empty() ? "missing bearer token" : "unknown bearer token",
           {}},
          request.version(), true, target.path);
      res.set(beast_http::field::www_authenticate, "Bearer realm=\"checkoutd\"");
      return res;
    }
    if (!Authenticator::allows(ctx.principal->role, m.route->access)) {
      throw ProblemError(ProblemType::forbidden, "role " + std::string(role_name(ctx.principal->role)) +
                                                     " may not " + std::string(request.method_string()) + " " +
                                                     target.path);
    }
  }
  return m.route->handler(ctx);
}

Response ServerContext::handle(const Request& request) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string route = "unmatched";
  const std::string instance(request.target().substr(0, request.target().find('?')));
  Response res;
  try {
    res = dispatch(request, &route);
  } catch (const ProblemError& e) {
    res = make_problem_response(e.problem(), request.version(), true, instance);
  } catch (const BackendUnavailable& e) {
    res = make_problem_response({ProblemType::unavailable, e.what(), {}}, request.version(), true, instance);
  } catch (const BackendInvalidRequest& e) {
    res = make_problem_response({ProblemType::invalid_request, e.what(), {}}, request.version(), true, instance);
  } catch (const std::exception& e) {
    log(LogLevel::error, std::string(request.method_string()) + " " + instance + ": " + e.what());
    res = make_problem_response({ProblemType::internal_error, "the server failed on this request; see its log", {}},
                                request.version(), true, instance);
  }
  finish(res, request);
  metrics.record_request(method_label(request.method()), route, res.result_int(),
                         std::chrono::steady_clock::now() - t0);
  return res;
}

void ServerContext::register_session(SessionBase* s, std::weak_ptr<SessionBase> weak,
                                     const boost::asio::ip::address& client) {
  std::lock_guard lock(sessions_mutex_);
  sessions_[s] = Registered{std::move(weak), client};
}

std::size_t ServerContext::client_session_count(const boost::asio::ip::address& client) const {
  std::lock_guard lock(sessions_mutex_);
  std::size_t n = 0;
  for (const auto& [ptr, r] : sessions_) n += r.client == client ? 1 : 0;
  return n;
}

void ServerContext::unregister_session(SessionBase* s) {
  std::lock_guard lock(sessions_mutex_);
  sessions_.erase(s);
}

std::size_t ServerContext::session_count() const {
  std::lock_guard lock(sessions_mutex_);
  return sessions_.size();
}

void ServerContext::for_each_session(bool force) {
  std::vector<std::shared_ptr<SessionBase>> live;
  {
    std::lock_guard lock(sessions_mutex_);
    for (auto& [ptr, r] : sessions_) {
      if (auto s = r.session.lock()) live.push_back(std::move(s));
    }
  }
  for (auto& s : live) {
    if (force) s->force_close();
    else s->shutdown();
  }
}

}  // namespace checkout::http

namespace checkout::http {

UpgradeDecision ServerContext::decide_upgrade(const Request& request) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string route = "unmatched";
  UpgradeDecision d = decide_upgrade(request, &route);
  // 101 stands for "handed to a stream"; the stream's own life is in the websocket metrics.
  metrics.record_request("GET", route, d.refusal ? d.refusal->result_int() : 101u,
                         std::chrono::steady_clock::now() - t0);
  return d;
}

UpgradeDecision ServerContext::decide_upgrade(const Request& request, std::string* route_label) {
  UpgradeDecision d;
  auto refuse = [&](const Problem& p) {
    d.refusal = make_problem_response(p, request.version(), false);
    finish(*d.refusal, request);
    return d;
  };
  try {
    const Target target = parse_target(to_std(request.target()));
    Router::Match m = router.match(beast_http::verb::get, target.path);
    const bool checkout_stream = m.route && m.route->pattern == "/v1/checkouts/{id}/stream";
    const bool lane_stream = m.route && m.route->pattern == "/v1/lanes/{lane}/stream";
    if (!checkout_stream && !lane_stream) return refuse({ProblemType::not_found, "no stream at " + target.path, {}});
    *route_label = m.route->pattern;
    // Browsers cannot set headers on a WebSocket: the token may come as access_token.
    std::optional<Principal> who = auth.authenticate_header(to_std(request[beast_http::field::authorization]));
    auto token = target.query.find("access_token");
    if (!who && token != target.query.end()) who = auth.authenticate_secret(token->second);
    if (!who) return refuse({ProblemType::unauthorized, "missing or unknown bearer token", {}});
    if (!Authenticator::allows(who->role, m.route->access))
      return refuse({ProblemType::forbidden, "role may not read streams", {}});
    auto after = target.query.find("after_seq");
    d.after_seq = after == target.query.end() ? 0 : parse_count("after_seq", after->second);
    if (checkout_stream) {
      const std::string& id = m.params.at("id");
      if (!backend->get_checkout(id)) return refuse({ProblemType::not_found, "no checkout " + id, {}});
      d.topic = {StreamTopic::Kind::checkout, id};
      d.initial_checkout = id;
    } else {
      const std::string& lane = m.params.at("lane");
      std::optional<Lane> found;
      for (Lane& l : backend->lanes()) {
        if (l.name == lane) found = std::move(l);
      }
      if (!found) return refuse({ProblemType::not_found, "no lane " + lane, {}});
      d.topic = {StreamTopic::Kind::lane, lane};
      auto only = target.query.find("checkout_id");
      if (only != target.query.end()) {
        // Replaying another lane's checkout on this lane's stream would leak it
        // to a client that only asked for this lane.
        auto c = backend->get_checkout(only->second);
        if (!c || c->lane != lane)
          return refuse({ProblemType::not_found, "no checkout " + only->second + " on lane " + lane, {}});
        d.initial_checkout = only->second;
      }
      else if (found->current_checkout) d.initial_checkout = *found->current_checkout;
      // after_seq counts within one checkout: without a named or active one it means nothing.
      if (d.initial_checkout.empty()) d.after_seq = 0;
    }
    return d;
  } catch (const ProblemError& e) {
    return refuse(e.problem());
  } catch (const BackendUnavailable& e) {
    return refuse({ProblemType::unavailable, e.what(), {}});
  } catch (const std::exception& e) {
    log(LogLevel::error, std::string("stream upgrade: ") + e.what());
    return refuse({ProblemType::internal_error, "the server failed on this request; see its log", {}});
  }
}

}  // namespace checkout::http
