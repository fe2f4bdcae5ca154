// Ledger write throughput: one line item per transaction, synchronous=FULL, WAL.
// Run: build/bench/ledger_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "ledger/ledger.h"

namespace {

// A fresh ledger file with one open checkout, removed when the benchmark ends.
struct BenchLedger {
  explicit BenchLedger(const std::string& tag)
      : dir(std::filesystem::temp_directory_path() / ("checkout_bench_" + tag + "_" + std::to_string(getpid()))) {
    std::filesystem::remove_all(dir);
    ledger = std::make_unique<checkout::ledger::Ledger>(dir / "ledger.db");
    id = ledger->create_checkout("lane-bench", {{"bench", true}}, "EUR", std::nullopt, "");
    item.gtin14 = "05012345678900";
    item.symbology = "EAN-13";
    item.raw_text = "5012345678900";
    item.price_cents = 499;
  }
  ~BenchLedger() {
    ledger.reset();
    std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
  std::unique_ptr<checkout::ledger::Ledger> ledger;
  std::string id;
  checkout::ledger::LineItemInput item;
};

void BM_LineItemPerTransaction(benchmark::State& state) {
  BenchLedger b("write");
  for (auto _ : state) benchmark::DoNotOptimize(b.ledger->append_line_item(b.id, b.item));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LineItemPerTransaction)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_CheckoutQuery(benchmark::State& state) {
  BenchLedger b("query");
  for (int i = 0; i < 20; ++i) b.ledger->append_line_item(b.id, b.item);
  for (auto _ : state) benchmark::DoNotOptimize(b.ledger->checkout(b.id));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CheckoutQuery)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
