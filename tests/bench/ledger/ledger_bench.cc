// Ledger write throughput: one line item per transaction, synchronous=FULL, WAL.
// Run: build/bench/ledger_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "ledger/ledger.h"

namespace {

void BM_LineItemPerTransaction(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / ("checkout_bench_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  checkout::ledger::Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-bench", {{"bench", true}}, "EUR", std::nullopt, "");
  checkout::ledger::LineItemInput li;
  li.gtin14 = "05012345678900";
  li.symbology = "EAN-13";
  li.raw_text = "5012345678900";
  li.price_cents = 499;
  for (auto _ : state) benchmark::DoNotOptimize(l.append_line_item(id, li));
  state.SetItemsProcessed(state.iterations());
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LineItemPerTransaction)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_CheckoutQuery(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / ("checkout_bench_q_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  checkout::ledger::Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-bench", {{"bench", true}}, "EUR", std::nullopt, "");
  checkout::ledger::LineItemInput li;
  li.gtin14 = "05012345678900";
  li.symbology = "EAN-13";
  li.raw_text = "5012345678900";
  li.price_cents = 499;
  for (int i = 0; i < 20; ++i) l.append_line_item(id, li);
  for (auto _ : state) benchmark::DoNotOptimize(l.checkout(id));
  state.SetItemsProcessed(state.iterations());
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CheckoutQuery)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
