#include "http/auth.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

namespace checkout::http {
namespace {

// Constant time in the length of the longer input, so timing reveals neither
// a prefix match nor which token was close.
bool equal_constant_time(std::string_view a, std::string_view b) {
  const std::size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char ca = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char cb = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(ca ^ cb);
  }
  return diff == 0;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

}  // namespace

bool is_placeholder_secret(std::string_view secret) {
  // The example config's secrets and the usual stand-ins for "put yours here".
  static constexpr std::string_view kMarks[] = {"replace", "changeme", "change-me", "change_me", "placeholder",
                                                "your-secret", "example", "xxxxxxxx"};
  std::string lower(secret);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (std::string_view m : kMarks)
    if (lower.find(m) != std::string::npos) return true;
  return false;
}

std::string_view role_name(Role role) {
  switch (role) {
    case Role::pos: return "pos";
    case Role::operator_role: return "operator";
    case Role::read_only: return "read-only";
  }
  return "read-only";
}

Role parse_role(std::string_view name) {
  if (name == "pos") return Role::pos;
  if (name == "operator") return Role::operator_role;
  if (name == "read-only") return Role::read_only;
  throw std::invalid_argument("unknown token role '" + std::string(name) +
                              "' (expected pos, operator or read-only)");
}

Authenticator::Authenticator(std::vector<Token> tokens) : tokens_(std::move(tokens)) {
  std::set<std::string> names, secrets;
  for (const Token& t : tokens_) {
    if (t.name.empty()) throw std::invalid_argument("token without a name");
    if (t.secret.size() < 16)
      throw std::invalid_argument("token '" + t.name + "': secret shorter than 16 characters");
    if (is_placeholder_secret(t.secret))
      throw std::invalid_argument("token '" + t.name +
                                  "': the secret is a placeholder; generate one, e.g. `openssl rand -hex 32`");
    if (!names.insert(t.name).second) throw std::invalid_argument("token name '" + t.name + "' given twice");
    if (!secrets.insert(t.secret).second)
      throw std::invalid_argument("token '" + t.name + "': secret also used by another token");
  }
}

std::optional<Principal> Authenticator::authenticate_secret(std::string_view secret) const {
  std::optional<Principal> found;
  // No early exit: every token is compared, whatever matches.
  for (const Token& t : tokens_) {
    if (equal_constant_time(secret, t.secret) && !found) found = Principal{t.name, t.role};
  }
  return found;
}

std::optional<Principal> Authenticator::authenticate_header(std::string_view authorization) const {
  constexpr std::string_view scheme = "bearer";
  if (authorization.size() <= scheme.size() + 1) return std::nullopt;
  if (!iequals(authorization.substr(0, scheme.size()), scheme) || authorization[scheme.size()] != ' ')
    return std::nullopt;
  std::string_view secret = authorization.substr(scheme.size() + 1);
  while (!secret.empty() && secret.front() == ' ') secret.remove_prefix(1);
  while (!secret.empty() && secret.back() == ' ') secret.remove_suffix(1);
  if (secret.empty()) return std::nullopt;
  return authenticate_secret(secret);
}

bool Authenticator::allows(Role role, Access access) {
  switch (access) {
    case Access::open:
    case Access::read: return true;
    case Access::write: return role == Role::pos || role == Role::operator_role;
    case Access::operate: return role == Role::operator_role;
  }
  return false;
}

}  // namespace checkout::http
