#include "replication/settings.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <stdexcept>

namespace checkout::replication {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

int64_t integer(const json& j, const char* field, int64_t lo, int64_t hi) {
  const json& v = j[field];
  if (!v.is_number_integer()) fail(field, "expected an integer, got " + std::string(v.type_name()));
  const int64_t x = v.get<int64_t>();
  if (x < lo || x > hi)
    fail(field, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  return x;
}

std::string text(const json& j, const char* field) {
  const json& v = j[field];
  if (!v.is_string()) fail(field, "expected a string, got " + std::string(v.type_name()));
  return v.get<std::string>();
}

}  // namespace

bool is_store_id(const std::string& id) {
  static const std::regex re("[a-z0-9][a-z0-9_-]{0,63}");
  return std::regex_match(id, re);
}

Settings parse_settings(const json& j) {
  if (!j.is_object()) fail("(section)", "expected an object");
  static const std::set<std::string> known = {
      "store_id",     "connection_file", "connection_env",   "batch_size",       "poll_ms",
      "retry_min_ms", "retry_max_ms",    "lag_alert_events", "lag_alert_seconds"};
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) fail(k, "unknown field");
  Settings s;
  if (!j.contains("store_id")) fail("store_id", "missing (this store's name in the chain)");
  s.store_id = text(j, "store_id");
  if (!is_store_id(s.store_id))
    fail(
        "store_id",
        "'" + s.store_id +
            "': use 1-64 lower-case letters, digits, '-' and '_', starting with a letter or digit");
  if (j.contains("connection_file")) s.connection_file = text(j, "connection_file");
  if (j.contains("connection_env")) {
    s.connection_env = text(j, "connection_env");
    if (s.connection_env.empty()) fail("connection_env", "must name an environment variable");
  }
  if (j.contains("connection_file") && j.contains("connection_env"))
    fail("connection_file", "give connection_file or connection_env, not both");
  if (j.contains("batch_size")) s.batch_size = integer(j, "batch_size", 1, 100000);
  if (j.contains("poll_ms")) s.poll = std::chrono::milliseconds(integer(j, "poll_ms", 10, 60000));
  if (j.contains("retry_min_ms"))
    s.retry_min = std::chrono::milliseconds(integer(j, "retry_min_ms", 10, 600000));
  if (j.contains("retry_max_ms"))
    s.retry_max = std::chrono::milliseconds(integer(j, "retry_max_ms", 10, 3600000));
  if (s.retry_max < s.retry_min) fail("retry_max_ms", "must not be below retry_min_ms");
  if (j.contains("lag_alert_events"))
    s.lag_alert_events = integer(j, "lag_alert_events", 1, int64_t{1} << 40);
  if (j.contains("lag_alert_seconds"))
    s.lag_alert_age = std::chrono::seconds(integer(j, "lag_alert_seconds", 1, 86400 * 365));
  return s;
}

json describe(const Settings& s) {
  return {{"store_id", s.store_id},
          {"connection", s.connection_file ? "from file " + s.connection_file->string()
                                           : "from environment variable " + s.connection_env},
          {"batch_size", s.batch_size},
          {"poll_ms", s.poll.count()},
          {"retry_min_ms", s.retry_min.count()},
          {"retry_max_ms", s.retry_max.count()},
          {"lag_alert_events", s.lag_alert_events},
          {"lag_alert_seconds", s.lag_alert_age.count()}};
}

std::string resolve_conninfo(const Settings& s) {
  std::string v;
  if (s.connection_file) {
    std::ifstream in(*s.connection_file);
    if (!in)
      throw std::runtime_error("replication.connection_file " + s.connection_file->string() +
                               ": cannot read");
    v.assign(std::istreambuf_iterator<char>(in), {});
    while (!v.empty() && (v.back() == '\n' || v.back() == '\r' || v.back() == ' ')) v.pop_back();
    if (v.empty())
      throw std::runtime_error("replication.connection_file " + s.connection_file->string() +
                               ": empty");
  } else {
    const char* e = std::getenv(s.connection_env.c_str());
    if (!e || !*e)
      throw std::runtime_error("replication: environment variable " + s.connection_env +
                               " is not set (it holds the central database's connection string)");
    v = e;
  }
  return v;
}

}  // namespace checkout::replication
