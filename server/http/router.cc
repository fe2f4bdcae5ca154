#include "http/router.h"

#include <stdexcept>

namespace checkout::http {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> parts;
  if (!path.empty() && path.front() == '/') path.remove_prefix(1);
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = path.find('/', start);
    parts.push_back(path.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start));
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return parts;
}

}  // namespace

std::string percent_decode(std::string_view in, bool plus_is_space) {
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '%') {
      const int hi = i + 2 < in.size() ? hex_value(in[i + 1]) : -1;
      const int lo = i + 2 < in.size() ? hex_value(in[i + 2]) : -1;
      if (hi < 0 || lo < 0) throw ProblemError(ProblemType::malformed_request, "bad percent-encoding in the request target");
      const char decoded = static_cast<char>(hi * 16 + lo);
      if (decoded == '\0') throw ProblemError(ProblemType::malformed_request, "NUL byte in the request target");
      out.push_back(decoded);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

Target parse_target(std::string_view target) {
  if (target.empty() || target.front() != '/')
    throw ProblemError(ProblemType::malformed_request, "request target must start with '/'");
  Target t;
  const std::size_t q = target.find('?');
  std::string_view path = target.substr(0, q);
  const std::size_t hash = path.find('#');
  if (hash != std::string_view::npos) path = path.substr(0, hash);
  // Decoding per segment keeps an encoded '/' (%2F) from creating a new segment.
  t.path.reserve(path.size());
  for (std::string_view part : split_path(path)) {
    t.path.push_back('/');
    const std::string seg = percent_decode(part, false);
    if (seg.find('/') != std::string::npos)
      throw ProblemError(ProblemType::malformed_request, "encoded '/' in a path segment");
    t.path += seg;
  }
  if (q != std::string_view::npos) {
    std::string_view query = target.substr(q + 1);
    const std::size_t qhash = query.find('#');
    if (qhash != std::string_view::npos) query = query.substr(0, qhash);
    std::size_t start = 0;
    while (start <= query.size()) {
      std::size_t amp = query.find('&', start);
      if (amp == std::string_view::npos) amp = query.size();
      const std::string_view pair = query.substr(start, amp - start);
      if (!pair.empty()) {
        const std::size_t eq = pair.find('=');
        std::string key = percent_decode(pair.substr(0, eq), true);
        std::string value = eq == std::string_view::npos ? std::string() : percent_decode(pair.substr(eq + 1), true);
        t.query[std::move(key)] = std::move(value);
      }
      start = amp + 1;
    }
  }
  return t;
}

const std::string& RequestContext::param(std::string_view name) const {
  auto it = params.find(name);
  if (it == params.end()) throw std::logic_error("route has no parameter " + std::string(name));
  return it->second;
}

std::optional<std::string> RequestContext::query(std::string_view name) const {
  auto it = target.query.find(name);
  if (it == target.query.end()) return std::nullopt;
  return it->second;
}

std::vector<Router::Segment> Router::compile(const std::string& pattern) {
  if (pattern.empty() || pattern.front() != '/') throw std::invalid_argument("route pattern must start with '/': " + pattern);
  std::vector<Segment> segs;
  for (std::string_view part : split_path(pattern)) {
    Segment s;
    if (!part.empty() && part.front() == '{') {
      const std::size_t close = part.find('}');
      if (close == std::string_view::npos || close == 1)
        throw std::invalid_argument("bad parameter in route pattern: " + pattern);
      s.is_param = true;
      s.text = std::string(part.substr(1, close - 1));
      s.suffix = std::string(part.substr(close + 1));
    } else {
      if (part.find_first_of("{}") != std::string_view::npos)
        throw std::invalid_argument("bad literal in route pattern: " + pattern);
      s.text = std::string(part);
    }
    segs.push_back(std::move(s));
  }
  return segs;
}

bool Router::match_path(const std::vector<Segment>& segs, const std::vector<std::string_view>& parts,
                        std::map<std::string, std::string, std::less<>>* params) {
  if (segs.size() != parts.size()) return false;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    std::string_view p = parts[i];
    if (!s.is_param) {
      if (p != s.text) return false;
      continue;
    }
    if (p.size() <= s.suffix.size() || p.substr(p.size() - s.suffix.size()) != s.suffix) return false;
    const std::string_view value = p.substr(0, p.size() - s.suffix.size());
    if (value.find(':') != std::string_view::npos) return false;
    if (params) (*params)[s.text] = std::string(value);
  }
  return true;
}

void Router::add(beast_http::verb method, std::string pattern, Access access, Handler handler) {
  for (const Route& r : routes_) {
    if (r.method == method && r.pattern == pattern)
      throw std::invalid_argument("route given twice: " + pattern);
  }
  compiled_.push_back(compile(pattern));
  routes_.push_back(Route{method, std::move(pattern), access, std::move(handler)});
}

Router::Match Router::match(beast_http::verb method, std::string_view path) const {
  Match m;
  const std::vector<std::string_view> parts = split_path(path);
  for (std::size_t i = 0; i < routes_.size(); ++i) {
    std::map<std::string, std::string, std::less<>> params;
    if (!match_path(compiled_[i], parts, &params)) continue;
    if (routes_[i].method == method) {
      m.route = &routes_[i];
      m.params = std::move(params);
      m.allowed.clear();
      return m;
    }
    m.allowed.push_back(routes_[i].method);
  }
  return m;
}

}  // namespace checkout::http
