// Load on a real checkoutd (started as a process with the scripted fake
// plugins, loopback): requests/s and latency percentiles for GET of a checkout
// and a ledger query, and 100 WebSocket clients on one lane stream.
//
//   build/bench/http_load_bench            (deploy/bench.sh http runs it 5 times)
// Counters: req_per_s, p50_us, p99_us; for the stream: events_per_client_s,
// msgs_per_s (all clients), delivery_p99_ms, complete (clients without gap).

#include <benchmark/benchmark.h>

#include <memory>

#include "integration/checkoutd_process.h"
#include "load_client.h"
#include "http/server.h"
#include "server/http/fake_api_backend.h"
#include "server/http/test_client.h"

namespace checkout::http::bench {
namespace {

using integration::CheckoutdProcess;
using integration::TempDir;
using nlohmann::json;
namespace asio = boost::asio;
namespace bhttp = boost::beast::http;

json scene(int items, int delay_ms) {
  json list = json::array();
  const char* gtins[] = {"05012345678900", "04006381333931", "08712345678906"};
  for (int i = 0; i < items; ++i) list.push_back({{"gtin", gtins[i % 3]}});
  return {{"delay_ms", delay_ms}, {"items", list}};
}

// One server for the whole binary, with a ledger of finished checkouts.
struct Fixture {
  Fixture() : proc(dir.path, integration::fake_config(dir.path)) {
    testing::Client c(proc.endpoint);
    for (int i = 0; i < 20; ++i) {
      const auto r = c.request(bhttp::verb::post, "/v1/checkouts", integration::kPosToken,
                               json{{"lane", "lane-1"}, {"scene", scene(10, 0)}}.dump(),
                               {{"Idempotency-Key", "bench-seed-" + std::to_string(i)}});
      checkout_id = r.json()["id"];
      for (int k = 0; k < 400 && c.get("/v1/checkouts/" + checkout_id, integration::kReadToken).json()["state"] !=
                                    "completed";
           ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    }
  }
  TempDir dir;
  CheckoutdProcess proc;
  std::string checkout_id;
  int started = 0;
};

// One server for every benchmark that needs it, made on first use and stopped
// (process and temporary folder) by main before it returns: a filtered run that
// never uses it starts nothing.
std::unique_ptr<Fixture> g_fixture;

Fixture& fixture() {
  if (!g_fixture) g_fixture = std::make_unique<Fixture>();
  return *g_fixture;
}

void report(benchmark::State& state, const HttpLoadResult& r) {
  state.counters["req_per_s"] = r.requests_per_second();
  state.counters["p50_us"] = r.latency_us.p50;
  state.counters["p99_us"] = r.latency_us.p99;
  state.counters["errors"] = static_cast<double>(r.errors);
  state.SetIterationTime(r.seconds);
  if (r.errors) state.SetLabel("first error: " + r.first_error);
}

void BM_GetCheckout(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    report(state, run_http_load(f.proc.endpoint, "/v1/checkouts/" + f.checkout_id, integration::kReadToken,
                                static_cast<int>(state.range(0)), std::chrono::milliseconds(2000)));
  }
}
BENCHMARK(BM_GetCheckout)->ArgName("connections")->Arg(1)->Arg(8)->Arg(32)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

// A POS polling a checkout it has already seen: If-None-Match with its ETag, 304.
void BM_RevalidateCheckout(benchmark::State& state) {
  Fixture& f = fixture();
  // Its own connection is closed before the load's 32 (the per-client limit).
  const std::string tag = testing::Client(f.proc.endpoint)
                              .get("/v1/checkouts/" + f.checkout_id, integration::kReadToken)
                              .header(bhttp::field::etag);
  if (tag.empty()) state.SkipWithError("GET /v1/checkouts/{id} has no ETag");
  for (auto _ : state) {
    report(state, run_http_load(f.proc.endpoint, "/v1/checkouts/" + f.checkout_id, integration::kReadToken,
                                static_cast<int>(state.range(0)), std::chrono::milliseconds(2000), tag));
  }
}
BENCHMARK(BM_RevalidateCheckout)->ArgName("connections")->Arg(32)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_LedgerItems(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    report(state, run_http_load(f.proc.endpoint, "/v1/ledger/items?lane=lane-1&limit=100", integration::kReadToken,
                                static_cast<int>(state.range(0)), std::chrono::milliseconds(2000)));
  }
}
BENCHMARK(BM_LedgerItems)->ArgName("connections")->Arg(1)->Arg(8)->Arg(32)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_StreamFanout(benchmark::State& state) {
  Fixture& f = fixture();
  const int clients = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const StreamLoadResult r = run_stream_load(
        f.proc.endpoint, "/v1/lanes/lane-1/stream", integration::kReadToken, clients,
        [&] {
          testing::Client c(f.proc.endpoint);
          const auto res = c.request(bhttp::verb::post, "/v1/checkouts", integration::kPosToken,
                                     json{{"lane", "lane-1"}, {"scene", scene(30, 0)}}.dump(),
                                     {{"Idempotency-Key", "bench-stream-" + std::to_string(++f.started)}});
          if (res.status != 202) state.SkipWithError(("start failed: " + res.body).c_str());
        },
        std::chrono::seconds(60));
    if (!r.problem.empty()) state.SkipWithError(r.problem.c_str());
    state.SetIterationTime(r.seconds);
    state.counters["complete"] = r.clients_complete;
    state.counters["msgs_per_s"] = r.seconds > 0 ? r.messages / r.seconds : 0;
    state.counters["events_per_client"] = static_cast<double>(r.messages) / clients;
    state.counters["delivery_p50_ms"] = r.delivery_ms.p50;
    state.counters["delivery_p99_ms"] = r.delivery_ms.p99;
  }
}
BENCHMARK(BM_StreamFanout)->ArgName("clients")->Arg(100)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

// The HTTP layer alone: the same GET against the in-memory backend, in process
// (two I/O threads), to separate Beast + routing + JSON from SQLite.
void BM_InProcessGetCheckout(benchmark::State& state) {
  asio::io_context ioc;
  auto backend = std::make_shared<testing::FakeApiBackend>();
  ServerConfig cfg;
  cfg.endpoint = {asio::ip::make_address("127.0.0.1"), 0};
  cfg.tokens = {{"reader", integration::kReadToken, Role::read_only}};
  cfg.log = [](LogLevel, const std::string&) {};
  Server server(ioc, cfg, backend);
  server.start();
  const auto started = backend->start_checkout({"lane-1", {{"lane", "lane-1"}}, "k", "bench"});
  const std::string id = started.checkout->id;
  for (int i = 0; i < 10; ++i)
    backend->append(id, "item.added", {{"gtin14", "05012345678900"}, {"name", "Tea 80 bags"}, {"price_cents", 349}});
  std::vector<std::thread> io;
  for (int i = 0; i < 2; ++i) io.emplace_back([&] { ioc.run(); });
  for (auto _ : state) {
    report(state, run_http_load(server.local_endpoint(), "/v1/checkouts/" + id, integration::kReadToken,
                                static_cast<int>(state.range(0)), std::chrono::milliseconds(2000)));
  }
  server.stop();
  for (auto& t : io) t.join();
}
BENCHMARK(BM_InProcessGetCheckout)->ArgName("connections")->Arg(8)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace checkout::http::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  checkout::http::bench::g_fixture.reset();
  benchmark::Shutdown();
  return 0;
}
