// Ledger shipping: a thread that follows the store's SQLite ledger in gseq order
// and writes it into the chain's central PostgreSQL, batch by batch, each batch
// one transaction that also moves the store's cursor. A checkout never waits for
// it: it has its own thread and its own read-only SQLite connection, and while the
// central database is away it retries with a doubling, capped wait.
#ifndef CHECKOUT_SERVER_REPLICATION_SHIPPER_H_
#define CHECKOUT_SERVER_REPLICATION_SHIPPER_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "replication/settings.h"

namespace checkout::replication {

/// What the shipper knows now (a snapshot).
struct ShipperStatus {
  bool connected = false;
  int64_t local_gseq = 0;    ///< newest event in the store's ledger
  int64_t central_gseq = 0;  ///< the store's cursor in the central database, as last seen
  int64_t lag_events = 0;    ///< events of the store not yet in the central copy
  double lag_seconds = 0;    ///< age of the oldest event not yet shipped, 0 when caught up
  int64_t batches = 0;       ///< batches this process committed
  int64_t events_shipped = 0;
  int64_t errors = 0;      ///< failed connects and batches
  std::string last_error;  ///< the latest failure, "" after a success
};

class Shipper {
 public:
  /// level: 0 debug, 1 info, 2 warning, 3 error (checkoutd's log levels).
  using LogFn =
      std::function<void(int level, const std::string& msg, const nlohmann::json& fields)>;

  /// @pre settings came from parse_settings; `conninfo` from resolve_conninfo.
  Shipper(Settings settings, std::string conninfo, std::filesystem::path ledger, LogFn log = {});
  Shipper(const Shipper&) = delete;
  Shipper& operator=(const Shipper&) = delete;
  /// Stops the thread (see stop()).
  ~Shipper();

  /// Starts the shipping thread. @pre not started.
  void start();
  /// Asks the thread to stop and joins it. A batch in flight finishes or is rolled
  /// back by the server; either way the cursor says where the next start resumes.
  void stop();

  ShipperStatus status() const;
  /// Prometheus text lines (checkoutd_replication_*).
  std::string metrics_text() const;
  /// "replication lag: ..." when the lag passes the configured alert, else nullopt.
  std::optional<std::string> degraded() const;
  const Settings& settings() const { return settings_; }

 private:
  void run();
  /// Waits `d` or until stop(); false when stopping.
  bool wait(std::chrono::milliseconds d);
  void note_error(const std::string& what);

  Settings settings_;
  std::string conninfo_;
  std::filesystem::path ledger_;
  LogFn log_;
  std::thread thread_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  ShipperStatus st_;
  /// When the oldest unshipped event happened (store clock); meaningful while lag_events > 0.
  std::chrono::system_clock::time_point oldest_unshipped_{};
};

/// "2026-12-14T01:45:12.345Z" as a time point. @throws std::invalid_argument.
std::chrono::system_clock::time_point parse_iso_utc(const std::string& at);

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_SHIPPER_H_
