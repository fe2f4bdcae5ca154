// The `replication` section of checkoutd's config: where the chain's central
// database is and how to ship to it.
#ifndef CHECKOUT_SERVER_REPLICATION_SETTINGS_H_
#define CHECKOUT_SERVER_REPLICATION_SETTINGS_H_

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace checkout::replication {

struct Settings {
  std::string store_id;  ///< this store in the chain: [a-z0-9][a-z0-9_-]{0,63}
  /// A file holding the libpq connection string (key=value or URI), or else the
  /// environment variable named here. The string is read at start and never logged.
  std::optional<std::filesystem::path> connection_file;
  std::string connection_env = "CHECKOUT_CENTRAL_DB";
  int64_t batch_size = 500;                    ///< events per transaction
  std::chrono::milliseconds poll{200};         ///< how often a caught-up shipper looks
  std::chrono::milliseconds retry_min{500};    ///< first wait after a failure
  std::chrono::milliseconds retry_max{30000};  ///< the wait doubles up to this
  int64_t lag_alert_events = 10000;            ///< health says degraded past this...
  std::chrono::seconds lag_alert_age{300};     ///< ...or when the oldest unshipped event is older
};

/// Reads the section. Unknown fields are errors.
/// @throws std::invalid_argument "<field>: <what is wrong>".
Settings parse_settings(const nlohmann::json& j);

/// The section as JSON for --check-config: where the connection string comes from,
/// never the string.
nlohmann::json describe(const Settings& s);

/// The connection string from the file or the environment.
/// @throws std::runtime_error naming the file or variable (not its content).
std::string resolve_conninfo(const Settings& s);

/// True for a valid store id.
bool is_store_id(const std::string& id);

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_SETTINGS_H_
