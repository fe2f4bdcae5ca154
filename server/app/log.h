// Structured logging: one JSON object per line on stderr, for journald and jq.
#ifndef CHECKOUT_SERVER_APP_LOG_H_
#define CHECKOUT_SERVER_APP_LOG_H_

#include <nlohmann/json.hpp>
#include <string>

namespace checkout::app {

enum class Level { debug = 0, info = 1, warning = 2, error = 3 };

/// @throws std::invalid_argument for a name other than debug/info/warning/error.
Level parse_level(const std::string& name);
void set_log_level(Level min);

/// {"ts": "...", "level": "...", "msg": "...", ...fields}. Thread-safe; one write per line.
void log(Level level, const std::string& msg, const nlohmann::json& fields = nlohmann::json::object());

}  // namespace checkout::app

#endif  // CHECKOUT_SERVER_APP_LOG_H_
