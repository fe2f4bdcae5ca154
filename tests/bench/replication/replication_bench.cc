// Ledger shipping into a local PostgreSQL (Debian's, fsync on, started in a temp
// folder): events/s shipped from a backlog, per batch size; and the lag while a
// store commits at its full rate with the shipper running beside it.
// Run: build/bench/replication_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>

#include "ledger/ledger.h"
#include "replication/central.h"
#include "replication/ledger_source.h"
#include "replication/shipper.h"
#include "server/replication/ledger_fill.h"
#include "server/replication/temp_postgres.h"

namespace {

using namespace checkout;
using namespace std::chrono_literals;

// One server and one filled ledger for the whole run.
struct World {
  World() : pg(true) {
    replication::PgConnection(pg.conninfo("postgres"), "bench").exec("CREATE DATABASE chain");
    conninfo = pg.conninfo("chain");
    replication::PgConnection db(conninfo, "bench");
    replication::migrate_central(db);
    ledger_file = pg.root() / "backlog.db";
    ledger::Ledger l(ledger_file);
    backlog_events = replication::testing::fill_ledger(l, 2000);
  }
  replication::testing::TempPostgres pg;
  std::string conninfo;
  std::filesystem::path ledger_file;
  int64_t backlog_events = 0;
  int next_store = 0;
};

// Destroyed at exit, which stops the server and removes its folder.
World* world() {
  static std::unique_ptr<World> w =
      replication::testing::postgres_bin_dir() ? std::make_unique<World>() : nullptr;
  return w.get();
}

// The whole backlog shipped as a fresh store each iteration, batch size = arg.
void BM_ShipBacklog(benchmark::State& state) {
  World* w = world();
  if (!w) {
    state.SkipWithError(replication::testing::kNoPostgres);
    return;
  }
  replication::PgConnection db(w->conninfo, "bench");
  replication::LedgerSource src(w->ledger_file);
  int64_t shipped = 0;
  for (auto _ : state) {
    const std::string store = "bench-" + std::to_string(w->next_store++);
    int64_t cursor = replication::open_store(db, store);
    while (true) {
      const auto b = src.read(cursor, state.range(0));
      if (b.hi == b.lo) break;
      replication::write_batch(db, store, b);
      cursor = b.hi;
      shipped += b.events;
    }
  }
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(shipped), benchmark::Counter::kIsRate);
  state.counters["backlog_events"] = static_cast<double>(w->backlog_events);
}
BENCHMARK(BM_ShipBacklog)
    ->Arg(10)
    ->Arg(100)
    ->Arg(500)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A writer commits single events as fast as the ledger takes them (synchronous=FULL)
// for 3 s while a Shipper (batch 500, poll 200 ms) ships them; samples the lag
// every 10 ms, then times the catch-up after the writer stops.
void BM_LagAtFullCommitRate(benchmark::State& state) {
  World* w = world();
  if (!w) {
    state.SkipWithError(replication::testing::kNoPostgres);
    return;
  }
  for (auto _ : state) {
    const auto file = w->pg.root() / ("live-" + std::to_string(w->next_store) + ".db");
    ledger::Ledger l(file);
    replication::Settings s;
    s.store_id = "live-" + std::to_string(w->next_store++);
    s.batch_size = state.range(0);
    replication::Shipper shipper(s, w->conninfo, file);
    shipper.start();
    std::atomic<bool> stop{false};
    std::atomic<int64_t> written{0};
    std::thread writer([&] {
      const std::string id =
          l.create_checkout("lane-1", {{"bench", true}}, "EUR", std::nullopt, "");
      while (!stop) {
        l.append_event(id, "robot.progress", {{"n", written.load()}});
        ++written;
      }
    });
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> lag_events, lag_seconds;
    while (std::chrono::steady_clock::now() - t0 < 3s) {
      std::this_thread::sleep_for(10ms);
      const auto st = shipper.status();
      lag_events.push_back(static_cast<double>(st.lag_events));
      lag_seconds.push_back(st.lag_seconds);
    }
    stop = true;
    writer.join();
    const double write_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int64_t total = replication::LedgerSource(file).max_gseq();
    const auto t1 = std::chrono::steady_clock::now();
    while (shipper.status().central_gseq < total) std::this_thread::sleep_for(1ms);
    const double catch_up =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? 0 : s / static_cast<double>(v.size());
    };
    auto p99 = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[static_cast<size_t>(0.99 * static_cast<double>(v.size() - 1))];
    };
    state.counters["commits_per_s"] = static_cast<double>(written.load()) / write_s;
    state.counters["lag_events_mean"] = mean(lag_events);
    state.counters["lag_events_p99"] = p99(lag_events);
    state.counters["lag_s_mean"] = mean(lag_seconds);
    state.counters["lag_s_p99"] = p99(lag_seconds);
    state.counters["catch_up_s"] = catch_up;
  }
}
BENCHMARK(BM_LagAtFullCommitRate)
    ->Arg(100)
    ->Arg(500)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
