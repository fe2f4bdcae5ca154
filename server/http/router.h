#pragma once

/// @file
/// Method + path pattern -> handler. Patterns are '/'-separated; a segment is a
/// literal ("checkouts"), a parameter ("{id}") or a parameter with a literal
/// suffix ("{id}:cancel"). Parameter values are percent-decoded and never
/// contain '/' or ':'.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "http/auth.h"
#include "http/problem.h"

namespace checkout::http {

/// Query parameters, percent-decoded; a repeated name keeps the last value.
using QueryParams = std::map<std::string, std::string, std::less<>>;

/// A request target split into its decoded path and query.
struct Target {
  std::string path;
  QueryParams query;
};

/// Splits and percent-decodes a request target ("/a/b?x=1&y=%20").
/// @throws ProblemError(malformed_request) for bad percent-encoding, a NUL, or a
///   target that is not origin-form.
Target parse_target(std::string_view target);

/// Decodes %XX escapes (and '+' as space when `plus_is_space`).
/// @throws ProblemError(malformed_request) on a bad escape.
std::string percent_decode(std::string_view in, bool plus_is_space);

/// What a handler sees.
struct RequestContext {
  const Request& request;
  const Target& target;
  std::map<std::string, std::string, std::less<>> params;  ///< path parameters
  std::optional<Principal> principal;                      ///< set unless Access::open

  /// A path parameter (the pattern guarantees it exists).
  const std::string& param(std::string_view name) const;
  /// A query parameter, or nullopt.
  std::optional<std::string> query(std::string_view name) const;
};

using Handler = std::function<Response(RequestContext&)>;

/// One route.
struct Route {
  beast_http::verb method = beast_http::verb::get;
  std::string pattern;
  Access access = Access::read;
  Handler handler;
};

/// The route table.
class Router {
 public:
  /// Adds a route.
  /// @throws std::invalid_argument for a malformed pattern or a duplicate
  ///   method + pattern.
  void add(beast_http::verb method, std::string pattern, Access access, Handler handler);

  struct Match {
    const Route* route = nullptr;  ///< null: see allowed
    std::map<std::string, std::string, std::less<>> params;
    /// When no route matched the method but some matched the path: their methods
    /// (for 405 + Allow). Empty with a null route: 404.
    std::vector<beast_http::verb> allowed;
  };

  /// Finds the route for a method and decoded path.
  Match match(beast_http::verb method, std::string_view path) const;

  const std::vector<Route>& routes() const { return routes_; }

 private:
  struct Segment {
    bool is_param = false;
    std::string text;    ///< literal, or parameter name
    std::string suffix;  ///< literal after a parameter
  };
  static std::vector<Segment> compile(const std::string& pattern);
  static bool match_path(const std::vector<Segment>& segs, const std::vector<std::string_view>& parts,
                         std::map<std::string, std::string, std::less<>>* params);

  std::vector<Route> routes_;
  std::vector<std::vector<Segment>> compiled_;
};

}  // namespace checkout::http
