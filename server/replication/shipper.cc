#include "replication/shipper.h"

#include <cassert>
#include <cstdio>
#include <ctime>
#include <memory>
#include <random>
#include <sstream>

#include "ledger/sqlite.h"
#include "replication/central.h"
#include "replication/ledger_source.h"
#include "replication/pg.h"

namespace checkout::replication {

std::chrono::system_clock::time_point parse_iso_utc(const std::string& at) {
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(at.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) < 6)
    throw std::invalid_argument("not an ISO 8601 UTC time: '" + at + "'");
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return std::chrono::system_clock::from_time_t(timegm(&tm)) + std::chrono::milliseconds(ms);
}

Shipper::Shipper(Settings settings, std::string conninfo, std::filesystem::path ledger, LogFn log)
    : settings_(std::move(settings)),
      conninfo_(std::move(conninfo)),
      ledger_(std::move(ledger)),
      log_(std::move(log)) {
  if (!log_) log_ = [](int, const std::string&, const nlohmann::json&) {};
}

Shipper::~Shipper() { stop(); }

void Shipper::start() {
  assert(!thread_.joinable());
  thread_ = std::thread([this] { run(); });
}

void Shipper::stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool Shipper::wait(std::chrono::milliseconds d) {
  std::unique_lock lock(mu_);
  return !cv_.wait_for(lock, d, [this] { return stopping_; });
}

void Shipper::note_error(const std::string& what) {
  std::lock_guard lock(mu_);
  ++st_.errors;
  st_.last_error = what;
  st_.connected = false;
}

void Shipper::run() {
  const std::string store = settings_.store_id;
  std::unique_ptr<LedgerSource> source;
  std::unique_ptr<PgConnection> pg;
  auto backoff = settings_.retry_min;
  std::mt19937 rng{std::random_device{}()};
  bool was_down = false;  // log a failure once, then once more when it is over
  int64_t failures_in_row = 0;
  int64_t cursor = 0;

  while (true) {
    {
      std::lock_guard lock(mu_);
      if (stopping_) break;
    }
    try {
      if (!source) source = std::make_unique<LedgerSource>(ledger_);
      const int64_t local = source->max_gseq();
      // Before the first contact the cursor is unknown: everything counts as unshipped.
      auto observe = [&] {
        const std::string oldest_at = cursor < local ? source->event_at(cursor + 1) : std::string();
        std::lock_guard lock(mu_);
        st_.local_gseq = local;
        st_.central_gseq = cursor;
        st_.lag_events = std::max<int64_t>(0, local - cursor);
        if (!oldest_at.empty()) oldest_unshipped_ = parse_iso_utc(oldest_at);
      };
      observe();
      if (!pg) {
        pg = std::make_unique<PgConnection>(conninfo_, "checkoutd-" + store);
        const int version = migrate_central(*pg);
        cursor = open_store(*pg, store);
        if (was_down) {
          log_(1, "central database reachable again",
               {{"store", store}, {"failed_attempts", failures_in_row}});
        } else {
          log_(1, "shipping the ledger to the central database",
               {{"store", store}, {"central_schema", version}, {"cursor", cursor}});
        }
        was_down = false;
        failures_in_row = 0;
        {
          std::lock_guard lock(mu_);
          st_.connected = true;
          st_.last_error.clear();
        }
        observe();
      }
      if (cursor > local)
        throw std::runtime_error("store '" + store + "': the central copy has events up to gseq " +
                                 std::to_string(cursor) + " but this ledger ends at " +
                                 std::to_string(local) +
                                 " (a different or restored ledger file?); not shipping");
      if (cursor == local) {
        if (!wait(settings_.poll)) break;
        continue;
      }
      const Batch b = source->read(cursor, settings_.batch_size);
      write_batch(*pg, store, b);
      cursor = b.hi;
      backoff = settings_.retry_min;
      std::lock_guard lock(mu_);
      ++st_.batches;
      st_.events_shipped += b.events;
      st_.central_gseq = cursor;
      st_.lag_events = st_.local_gseq - cursor;
      continue;
    } catch (const CursorMoved& e) {
      log_(3, "replication cursor moved under this shipper",
           {{"store", store}, {"error", e.what()}});
      note_error(e.what());
    } catch (const PgError& e) {
      if (!was_down)
        log_(2, "central database unavailable; the store keeps selling and ships later",
             {{"store", store}, {"error", e.what()}});
      note_error(e.what());
      was_down = true;
    } catch (const ledger::LedgerError& e) {
      log_(3, "replication cannot read the ledger", {{"store", store}, {"error", e.what()}});
      note_error(e.what());
      source.reset();
    } catch (const std::exception& e) {
      if (failures_in_row == 0)
        log_(3, "replication stopped for now", {{"store", store}, {"error", e.what()}});
      note_error(e.what());
    }
    // Start over from the cursor on a fresh connection: whatever the last attempt
    // did or did not commit, the cursor says so.
    pg.reset();
    ++failures_in_row;
    // Jitter spreads the reconnects of many stores after a head-office outage.
    std::uniform_real_distribution<double> jitter(0.75, 1.25);
    const auto d = std::chrono::milliseconds(static_cast<int64_t>(backoff.count() * jitter(rng)));
    if (!wait(d)) break;
    backoff = std::min(backoff * 2, settings_.retry_max);
  }
}

ShipperStatus Shipper::status() const {
  std::lock_guard lock(mu_);
  ShipperStatus s = st_;
  if (s.lag_events > 0)
    s.lag_seconds = std::max(
        0.0, std::chrono::duration<double>(std::chrono::system_clock::now() - oldest_unshipped_)
                 .count());
  return s;
}

std::optional<std::string> Shipper::degraded() const {
  const ShipperStatus s = status();
  if (s.lag_events <= settings_.lag_alert_events &&
      s.lag_seconds <= settings_.lag_alert_age.count())
    return std::nullopt;
  std::ostringstream m;
  m << "replication lag: " << s.lag_events << " events, oldest "
    << static_cast<int64_t>(s.lag_seconds) << " s unshipped";
  if (!s.connected && !s.last_error.empty()) m << " (" << s.last_error << ")";
  return m.str();
}

std::string Shipper::metrics_text() const {
  const ShipperStatus s = status();
  const std::string l = "{store=\"" + settings_.store_id + "\"}";
  std::ostringstream m;
  auto metric = [&](const char* name, const char* type, const char* help, auto value) {
    m << "# HELP " << name << " " << help << "\n# TYPE " << name << " " << type << "\n"
      << name << l << " " << value << "\n";
  };
  metric("checkoutd_replication_connected", "gauge", "1 while connected to the central database.",
         s.connected ? 1 : 0);
  metric("checkoutd_replication_local_gseq", "gauge", "Newest event (gseq) in the store's ledger.",
         s.local_gseq);
  metric("checkoutd_replication_central_gseq", "gauge",
         "The store's cursor in the central database.", s.central_gseq);
  metric("checkoutd_replication_lag_events", "gauge", "Events not yet in the central database.",
         s.lag_events);
  metric("checkoutd_replication_lag_seconds", "gauge", "Age of the oldest event not yet shipped.",
         s.lag_seconds);
  metric("checkoutd_replication_batches_total", "counter",
         "Batches committed to the central database.", s.batches);
  metric("checkoutd_replication_events_total", "counter", "Events shipped by this process.",
         s.events_shipped);
  metric("checkoutd_replication_errors_total", "counter", "Failed connects and batches.", s.errors);
  return m.str();
}

}  // namespace checkout::replication
