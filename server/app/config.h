// checkoutd's configuration: a JSON file, then command-line flags over it.
#ifndef CHECKOUT_SERVER_APP_CONFIG_H_
#define CHECKOUT_SERVER_APP_CONFIG_H_

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "checkout/lane_manager.h"
#include "http/auth.h"
#include "http/limits.h"
#include "replication/settings.h"

namespace checkout::app {

/// A bad config file or flag; what() names the file, the field and what is wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Config {
  std::string listen_host = "127.0.0.1";
  uint16_t listen_port = 8080;
  std::filesystem::path ledger = "var/ledger.db";
  std::optional<std::filesystem::path> catalogue;  ///< seeds the product table at start
  std::string currency = "EUR";
  std::vector<std::filesystem::path> plugin_dirs;  ///< searched in order
  std::filesystem::path web_root;                   ///< operator page; empty = none
  std::filesystem::path artifacts_dir = "var/artifacts";
  std::vector<runner::LaneConfig> lanes;
  std::vector<http::Token> tokens;
  http::Limits limits;
  /// limits.cancel_grace_ms: how long a cancel or SIGTERM waits for a checkout's
  /// safe point before the plugin call it is in is abandoned (LaneOptions::stop_grace).
  std::chrono::milliseconds cancel_grace{10000};
  runner::RunnerConfig runner;
  std::string log_level = "info";  ///< debug | info | warning | error
  /// One I/O thread carries a store's traffic; the handlers do the SQLite reads
  /// and the JSON, so there is one per core (at least 2, so one slow read never
  /// holds up every request).
  size_t io_threads = 1;
  size_t handler_threads = std::max<size_t>(2, std::thread::hardware_concurrency());
  bool check_only = false;  ///< --check-config: validate, print, exit
  /// Ledger shipping to the chain's central database; none when absent.
  std::optional<replication::Settings> replication;
};

/// What parse_command_line decided.
struct Invocation {
  enum class Action { run, help, version } action = Action::run;
  Config config;
};

/// Defaults that run with no config at all: 127.0.0.1:8080, var/ledger.db, one
/// lane "lane-1" with robot_sim, grasp_klingbeil and barcode_retail, plugins from
/// the build or install tree next to the executable `argv0`.
Config default_config(const std::filesystem::path& argv0);

/// Applies a config JSON object over `c`. Unknown keys are errors (a typo must not
/// silently fall back to a default). @throws ConfigError naming `source` and the field.
void apply_config_json(Config& c, const nlohmann::json& j, const std::string& source);

/// What a real start would refuse that the field readers cannot see alone: the
/// token set (short, repeated or placeholder secrets). --check-config runs it too.
/// @throws ConfigError naming the field.
void validate(const Config& c);

/// Reads --config FILE first, then every other flag over it, then validate().
/// @throws ConfigError for an unknown flag, a missing value or a bad value.
Invocation parse_command_line(int argc, const char* const* argv);

/// The --help text, documenting every option and the config file's fields.
std::string help_text();

/// The effective configuration as JSON (token secrets masked), for --check-config.
nlohmann::json describe(const Config& c);

}  // namespace checkout::app

#endif  // CHECKOUT_SERVER_APP_CONFIG_H_
