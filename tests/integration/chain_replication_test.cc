// Three checkoutd processes as three stores of a chain ship their ledgers into one
// real PostgreSQL while simulated checkouts run (the scripted fake plugins); the
// database is stopped and started twice and one store is SIGKILLed and restarted.
// Afterwards every event of every store is in the central copy exactly once, in
// gseq order, and checkout-chain verify agrees for each store.

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "integration/checkoutd_process.h"
#include "ledger/sqlite.h"
#include "replication/pg.h"
#include "server/http/test_client.h"
#include "server/replication/temp_postgres.h"

namespace checkout::integration {
namespace {

using http::testing::Client;
using http::testing::Reply;
using nlohmann::json;
using replication::PgConnection;
using namespace std::chrono_literals;
namespace bhttp = boost::beast::http;

struct Store {
  std::string id;
  TempDir dir;
  json config;
  std::unique_ptr<CheckoutdProcess> proc;
  std::mutex mu;  // guards proc's endpoint for the drivers
  boost::asio::ip::tcp::endpoint endpoint() {
    std::lock_guard lock(mu);
    return proc->endpoint;
  }
  void restart() {
    auto p = std::make_unique<CheckoutdProcess>(dir.path, config);
    std::lock_guard lock(mu);
    proc = std::move(p);
  }
};

// Runs checkouts on one lane of `s` until `stop`, riding over the store's restart.
void drive(Store& s, const std::string& lane, const std::atomic<bool>& stop,
           std::atomic<int>& done) {
  const json scene = {{"delay_ms", 1},
                      {"items",
                       {{{"gtin", "05012345678900"}},
                        {{"gtin", "04006381333931"}},
                        {{"gtin", "08712345678906"}, {"lifts", {"slipped"}}}}}};
  int n = 0;
  while (!stop) {
    try {
      Client c(s.endpoint(), 5s);
      while (!stop) {
        const std::string key = s.id + "-" + lane + "-" + std::to_string(n++);
        Reply r =
            c.request(bhttp::verb::post, "/v1/checkouts", kPosToken,
                      json{{"lane", lane}, {"scene", scene}}.dump(), {{"Idempotency-Key", key}});
        if (r.status != 202) {
          std::this_thread::sleep_for(20ms);
          continue;
        }
        const std::string id = r.json()["id"];
        for (int i = 0; i < 500 && !stop; ++i) {
          const std::string state = c.get("/v1/checkouts/" + id, kReadToken).json()["state"];
          if (state == "completed" || state == "aborted" || state == "canceled") {
            ++done;
            break;
          }
          if (state == "needs_attention") {
            c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken);
          }
          std::this_thread::sleep_for(5ms);
        }
      }
    } catch (const std::exception&) {
      std::this_thread::sleep_for(100ms);  // the store is restarting
    }
  }
}

// gseq, checkout_id and seq of every event of the store's ledger, in gseq order.
std::vector<std::string> local_events(const fs::path& ledger) {
  ledger::Connection db(ledger, true);
  auto s = db.prepare("SELECT gseq || ' ' || checkout_id || ' ' || seq FROM events ORDER BY gseq");
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(0));
  return out;
}

std::vector<std::string> central_events(PgConnection& db, const std::string& store) {
  auto r = db.exec(
      "SELECT gseq || ' ' || checkout_id || ' ' || seq FROM events WHERE store_id = $1 ORDER BY "
      "gseq",
      {store});
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
  return out;
}

int64_t central_cursor(const std::string& conninfo, const std::string& store) {
  try {
    PgConnection db(conninfo, "test");
    auto r = db.exec("SELECT last_gseq FROM store_cursors WHERE store_id = $1", {store});
    return r.rows() ? r.int64(0, 0) : -1;
  } catch (const replication::PgError&) {
    return -1;
  }
}

int64_t local_max(const fs::path& ledger) {
  ledger::Connection db(ledger, true);
  auto s = db.prepare("SELECT coalesce(max(gseq), 0) FROM events");
  s.step();
  return s.int64(0);
}

TEST(ChainReplication, ThreeStoresShipExactlyOnceThroughTwoOutagesAndAKilledStore) {
  if (!replication::testing::postgres_bin_dir()) GTEST_SKIP() << replication::testing::kNoPostgres;
  replication::testing::TempPostgres pg;
  PgConnection(pg.conninfo("postgres"), "test").exec("CREATE DATABASE chain");
  const std::string conninfo = pg.conninfo("chain");

  std::vector<std::unique_ptr<Store>> stores;
  for (int i = 1; i <= 3; ++i) {
    auto s = std::make_unique<Store>();
    s->id = "store-" + std::to_string(i);
    std::ofstream(s->dir.path / "central.conn") << conninfo << "\n";
    s->config = fake_config(s->dir.path);
    s->config["replication"] = {
        {"store_id", s->id},    {"connection_file", (s->dir.path / "central.conn").string()},
        {"batch_size", 50},     {"poll_ms", 50},
        {"retry_min_ms", 50},   {"retry_max_ms", 400},
        {"lag_alert_events", 5}};
    stores.push_back(std::move(s));
  }
  // Started together: their first connections race to migrate the empty database.
  std::vector<std::thread> starters;
  for (auto& s : stores) starters.emplace_back([&s] { s->restart(); });
  for (auto& t : starters) t.join();

  std::atomic<bool> stop{false};
  std::atomic<int> done{0};
  std::vector<std::thread> drivers;
  for (auto& s : stores)
    for (const char* lane : {"lane-1", "lane-2"})
      drivers.emplace_back(drive, std::ref(*s), lane, std::cref(stop), std::ref(done));

  Store& watched = *stores[0];
  auto health = [&] {
    try {
      Client c(watched.endpoint(), 5s);
      Reply r = c.get("/v1/health");
      return std::make_pair(r.status, r.json());
    } catch (const std::exception&) {
      return std::make_pair(0u, json());
    }
  };

  std::this_thread::sleep_for(3s);
  // Outage 1: the store stays healthy (200) and sells; health says why it is degraded.
  pg.stop();
  bool saw_degraded = false;
  for (int i = 0; i < 100 && !saw_degraded; ++i) {
    const auto [status, h] = health();
    if (status == 200 && h.value("status", "") == "degraded" && h.contains("degraded") &&
        !h.at("degraded").empty() &&
        h.at("degraded").at(0).get<std::string>().rfind("degraded: replication lag", 0) == 0)
      saw_degraded = true;
    std::this_thread::sleep_for(50ms);
  }
  const int done_before_up = done;
  std::this_thread::sleep_for(1s);
  EXPECT_GT(done.load(), done_before_up) << "checkouts stopped while the central database was down";
  pg.start();
  std::this_thread::sleep_for(3s);

  // A store dies mid-run and comes back.
  stores[1]->proc->kill(SIGKILL);
  std::this_thread::sleep_for(500ms);
  stores[1]->restart();
  std::this_thread::sleep_for(2s);

  // Outage 2.
  pg.stop();
  std::this_thread::sleep_for(2s);
  pg.start();
  std::this_thread::sleep_for(3s);
  stop = true;
  for (auto& t : drivers) t.join();
  EXPECT_TRUE(saw_degraded) << "health never reported the replication lag during the outage";
  EXPECT_GT(done.load(), 30) << "too few checkouts to mean anything";

  // Every store catches up (running checkouts have ended: no new events).
  for (auto& s : stores) {
    const fs::path ledger = s->dir.path / "ledger.db";
    bool caught_up = false;
    for (int i = 0; i < 600 && !caught_up; ++i) {
      caught_up = central_cursor(conninfo, s->id) == local_max(ledger);
      if (!caught_up) std::this_thread::sleep_for(50ms);
    }
    EXPECT_TRUE(caught_up) << s->id << ": central " << central_cursor(conninfo, s->id) << ", local "
                           << local_max(ledger) << "\n"
                           << s->proc->log_text();
  }
  // /metrics shows it.
  {
    Client c(watched.endpoint(), 5s);
    const std::string m = c.get("/metrics").body;
    EXPECT_NE(m.find("checkoutd_replication_lag_events{store=\"store-1\"} 0"), std::string::npos)
        << m;
    EXPECT_NE(m.find("checkoutd_replication_errors_total{store=\"store-1\"}"), std::string::npos);
  }

  PgConnection db(conninfo, "test");
  const std::string conn_file = (stores[0]->dir.path / "central.conn").string();
  for (auto& s : stores) {
    const fs::path ledger = s->dir.path / "ledger.db";
    const auto local = local_events(ledger);
    const auto central = central_events(db, s->id);
    ASSERT_GT(local.size(), 100u) << s->id;
    // Exactly once and in order: the same list, element by element.
    EXPECT_EQ(central.size(), local.size()) << s->id;
    EXPECT_TRUE(central == local) << s->id << ": the central copy differs from the ledger";
    const std::string cmd = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-chain --db-file " +
                            conn_file + " verify --store " + s->id + " --ledger " +
                            ledger.string() + " > " + (s->dir.path / "verify.txt").string() +
                            " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(s->dir.path / "verify.txt");
    const std::string out(std::istreambuf_iterator<char>(in), {});
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("\nagree\n"), std::string::npos) << out;
    std::string errors = "?";
    try {
      Client c(s->endpoint(), 5s);
      const std::string m = c.get("/metrics").body;
      const std::string key = "checkoutd_replication_errors_total{store=\"" + s->id + "\"} ";
      const auto at = m.find(key);
      if (at != std::string::npos)
        errors = m.substr(at + key.size(), m.find('\n', at) - at - key.size());
    } catch (const std::exception&) {
    }
    std::cout << s->id << ": " << local.size()
              << " events shipped exactly once; shipper errors ridden out "
              << "(this process): " << errors << "\n";
  }
  std::cout << "checkouts finished across the three stores: " << done.load() << "\n";
  for (auto& s : stores) s->proc->stop();
}

}  // namespace
}  // namespace checkout::integration
