#include "app/log.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <stdexcept>

namespace checkout::app {
namespace {
std::atomic<int> g_min{static_cast<int>(Level::info)};
const char* name_of(Level l) {
  switch (l) {
    case Level::debug: return "debug";
    case Level::info: return "info";
    case Level::warning: return "warning";
    case Level::error: return "error";
  }
  return "info";
}
}  // namespace

Level parse_level(const std::string& name) {
  for (Level l : {Level::debug, Level::info, Level::warning, Level::error})
    if (name == name_of(l)) return l;
  throw std::invalid_argument("unknown log level '" + name + "'");
}

void set_log_level(Level min) { g_min = static_cast<int>(min); }

void log(Level level, const std::string& msg, const nlohmann::json& fields) {
  if (static_cast<int>(level) < g_min) return;
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char ts[40];
  std::strftime(ts, sizeof ts, "%Y-%m-%dT%H:%M:%S", &tm);
  nlohmann::json line{{"ts", std::string(ts) + "." + std::to_string(1000 + ms % 1000).substr(1) + "Z"},
                      {"level", name_of(level)},
                      {"msg", msg}};
  if (fields.is_object()) line.update(fields);
  // One write(2) per line keeps lines whole when threads log at once.
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  const ssize_t ignored = ::write(STDERR_FILENO, text.data(), text.size());
  (void)ignored;
}

}  // namespace checkout::app
