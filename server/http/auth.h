#pragma once

/// @file
/// Bearer tokens with roles.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace checkout::http {

/// What a token may do. pos: start, cancel and read; operator: the same, plus
/// resume a checkout that needed a person; read_only: read only.
enum class Role { pos, operator_role, read_only };

/// The role's configuration name: "pos", "operator", "read-only".
std::string_view role_name(Role role);

/// Parses a role name as written in the config.
/// @throws std::invalid_argument naming the value and the accepted names.
Role parse_role(std::string_view name);

/// A configured token.
struct Token {
  std::string name;    ///< who holds it (logged, stored with ledger actions)
  std::string secret;  ///< the bearer value; at least 16 characters
  Role role = Role::read_only;
};

/// What a route requires.
enum class Access {
  open,   ///< no token (health, metrics, openapi, the web page)
  read,   ///< any valid token
  write,  ///< pos or operator
  operate,  ///< operator only (resume after needs_attention)
};

/// An authenticated caller.
struct Principal {
  std::string name;
  Role role = Role::read_only;
};

/// True for a secret that is a stand-in ("REPLACE-with-...", "changeme", ...):
/// a copied example config must not open the API to whoever read the example.
bool is_placeholder_secret(std::string_view secret);

/// Checks bearer tokens against the configured set.
class Authenticator {
 public:
  /// @throws std::invalid_argument for an empty or short secret, or a secret or
  ///   name given twice (the message names the token).
  explicit Authenticator(std::vector<Token> tokens);

  /// The principal of an `Authorization: Bearer <secret>` header value, or
  /// nullopt when missing, malformed or unknown. Compares in constant time.
  std::optional<Principal> authenticate_header(std::string_view authorization) const;

  /// The principal of a raw secret (the WebSocket `access_token` query parameter).
  std::optional<Principal> authenticate_secret(std::string_view secret) const;

  /// Whether `role` satisfies `access`.
  static bool allows(Role role, Access access);

 private:
  std::vector<Token> tokens_;
};

}  // namespace checkout::http
