// checkout-kill-test: SIGKILLs checkoutd at random points of simulated checkouts
// (robot_sim, grasp_klingbeil, barcode_retail; real HTTP and WebSocket on
// loopback; a real SQLite ledger) and restarts it each time. After every kill:
//   - the ledger passes PRAGMA integrity_check (checked on the file the kill left);
//   - every acknowledged item is there: each item.added / item.bagged event the
//     checkout's WebSocket stream delivered before the kill has its line in the
//     restarted server's GET /v1/checkouts/{id}, bagged lines not voided;
//   - the checkout the POST acknowledged exists and is final (recovery aborts it);
//   - no item charged twice: robot_sim scenes hold distinct items, so no checkout
//     in the ledger has two non-voided lines of one GTIN;
//   - the lane is usable again: the next checkout starts (202) and every
//     --finish-every restarts one runs to its end.
//
//   checkout-kill-test [--kills 100] [--seed 1] [--scenario single|cluttered|very-cluttered]
//                      [--max-kill-ms 20000] [--finish-every 10] [--keep DIR] [--build DIR]
// (--build: the build tree whose bin/checkoutd and plugins/ run; default this one)
// Prints one line per kill and a summary; exit 0 when every check passed.

#include <sqlite3.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "integration/checkoutd_process.h"
#include "server/http/test_client.h"

namespace checkout::integration {
namespace {

using http::testing::Client;
using http::testing::Reply;
using http::testing::WsClient;
using nlohmann::json;
namespace bhttp = boost::beast::http;
using Clock = std::chrono::steady_clock;
using tcp = boost::asio::ip::tcp;

struct Options {
  int kills = 100;
  unsigned seed = 1;
  std::string scenario = "cluttered";
  int max_kill_ms = 20000;
  int finish_every = 10;
  std::string keep;
  /// The build tree whose bin/checkoutd and plugins/ run (default: this one).
  std::string build = CHECKOUT_BINARY_DIR;
};

json robot_sim_config(const fs::path& dir, const std::string& build) {
  return {
      {"ledger", (dir / "ledger.db").string()},
      {"catalogue", std::string(CHECKOUT_SOURCE_DIR) + "/plugins/robot_sim/items.json"},
      {"artifacts_dir", (dir / "artifacts").string()},
      {"plugin_dirs", {build + "/plugins"}},
      {"plugins",
       {{"robot_driver", {{"name", "robot_sim"}, {"config", json::object()}}},
        {"grasp_planner", {{"name", "grasp_klingbeil"}, {"config", json::object()}}},
        {"barcode_reader", {{"name", "barcode_retail"}, {"config", json::object()}}}}},
      {"lanes", {{{"name", "lane-1"}}}},
      {"tokens",
       {{{"name", "pos-1"}, {"role", "pos"}, {"secret", kPosToken}},
        {{"name", "operator-1"}, {"role", "operator"}, {"secret", kOperatorToken}},
        {{"name", "reader-1"}, {"role", "read-only"}, {"secret", kReadToken}}}},
      {"log_level", "info"},
  };
}

/// What one checkout's stream acknowledged before the kill.
struct Acked {
  std::string id;
  std::map<std::int64_t, std::string> added;  // line_no -> gtin14
  std::set<std::int64_t> bagged;              // line_no
  bool terminal = false;
  int events = 0;
};

std::string integrity_check(const fs::path& file) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    std::string e = db ? sqlite3_errmsg(db) : "cannot open";
    sqlite3_close(db);
    return "open: " + e;
  }
  std::string result;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      if (!result.empty()) result += "; ";
      result += reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    }
  } else {
    result = std::string("prepare: ") + sqlite3_errmsg(db);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return result;
}

/// One request on a fresh connection: the server closes idle keep-alive
/// connections, and a kill test has long idle stretches.
struct Http {
  tcp::endpoint ep;
  Reply get(const std::string& target) const {
    return Client(ep, std::chrono::seconds(60)).get(target, kReadToken);
  }
  Reply post(const std::string& target, const std::string& body, const std::string& key) const {
    return Client(ep, std::chrono::seconds(60))
        .request(bhttp::verb::post, target, kPosToken, body, {{"Idempotency-Key", key}});
  }
};

Reply start(const Http& c, const std::string& scenario, unsigned scene_seed,
            const std::string& key) {
  const json body = {{"lane", "lane-1"}, {"scene", {{"scenario", scenario}, {"seed", scene_seed}}}};
  return c.post("/v1/checkouts", body.dump(), key);
}

void take(Acked& a, const json& m) {
  ++a.events;
  const std::string type = m.value("type", "");
  const json p = m.value("payload", json::object());
  if (type == "item.added") a.added[p.at("line_no").get<std::int64_t>()] = p.value("gtin14", "");
  if (type == "item.bagged") a.bagged.insert(p.at("line_no").get<std::int64_t>());
  if (m.value("terminal", false)) a.terminal = true;
}

/// Follows checkout `a.id` on its stream until `deadline` or its end.
void follow(const tcp::endpoint& ep, Acked& a, Clock::time_point deadline) {
  WsClient ws(ep, "/v1/checkouts/" + a.id + "/stream", kReadToken);
  if (ws.refused)
    throw std::runtime_error("stream refused: " + std::to_string(ws.handshake_status));
  while (!a.terminal) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return;
    auto m = ws.next(std::max(left, std::chrono::milliseconds(1)));
    if (!m) return;  // timeout (the deadline) or the stream closed
    take(a, *m);
  }
}

/// Problems with the restarted server's view of checkout `a`; empty when none.
std::vector<std::string> check_acked(const Http& c, const Acked& a) {
  std::vector<std::string> bad;
  const Reply r = c.get("/v1/checkouts/" + a.id);
  if (r.status != 200)
    return {"acknowledged checkout " + a.id + " missing: " + std::to_string(r.status)};
  const json co = r.json();
  const std::string state = co["state"];
  if (state != "aborted" && state != "completed" && state != "canceled")
    bad.push_back(a.id + " is " + state + " after restart");
  std::map<std::int64_t, json> lines;
  for (const json& i : co["items"]) lines[i["line"].get<std::int64_t>()] = i;
  for (const auto& [line, gtin] : a.added) {
    auto it = lines.find(line);
    if (it == lines.end())
      bad.push_back(a.id + ": acknowledged line " + std::to_string(line) + " lost");
    else if (it->second["gtin14"] != gtin)
      bad.push_back(a.id + ": line " + std::to_string(line) + " changed gtin");
  }
  for (std::int64_t line : a.bagged) {
    auto it = lines.find(line);
    if (it != lines.end() && it->second.value("voided", false))
      bad.push_back(a.id + ": bagged line " + std::to_string(line) + " voided");
  }
  return bad;
}

/// A GTIN with more than one non-voided line in any checkout of the ledger.
std::vector<std::string> check_no_double_charge(const Http& c) {
  std::vector<std::string> bad;
  const Reply list = c.get("/v1/checkouts?limit=1000");
  if (list.status != 200) return {"GET /v1/checkouts: " + std::to_string(list.status)};
  const json rows = list.json().contains("checkouts") ? list.json()["checkouts"] : list.json();
  for (const json& row : rows) {
    const std::string id = row["id"];
    const json co = c.get("/v1/checkouts/" + id).json();
    std::map<std::string, int> charged;
    for (const json& i : co["items"]) {
      if (!i.value("voided", false)) ++charged[i.value("gtin14", "")];
    }
    for (const auto& [gtin, n] : charged)
      if (n > 1) bad.push_back(id + ": " + gtin + " charged " + std::to_string(n) + " times");
  }
  return bad;
}

/// Runs one checkout to its end: one that waits for a person, or still runs after
/// 5 min (a slow robot on a loaded machine), is cancelled and must then end
/// within 2 min more.
std::optional<std::string> run_to_end(CheckoutdProcess& p, const Http& c, unsigned scene_seed,
                                      const std::string& key, Acked& a) {
  const Reply r = start(c, "single", scene_seed, key);
  if (r.status != 202)
    return "finishing checkout not started: " + std::to_string(r.status) + " " + r.body;
  a.id = r.json()["id"];
  const auto cancel_at = Clock::now() + std::chrono::minutes(5);
  const auto deadline = cancel_at + std::chrono::minutes(2);
  bool canceled = false;
  while (!a.terminal && Clock::now() < deadline) {
    follow(p.endpoint, a, std::min(deadline, Clock::now() + std::chrono::seconds(20)));
    const json co = c.get("/v1/checkouts/" + a.id).json();
    if (!canceled && (co["state"] == "needs_attention" || Clock::now() > cancel_at)) {
      c.post("/v1/checkouts/" + a.id + ":cancel", "", key + "-c");
      canceled = true;
    }
    if (co["state"] == "completed" || co["state"] == "canceled" || co["state"] == "aborted")
      a.terminal = true;
  }
  if (!a.terminal) return "checkout " + a.id + " did not end within 2 min of its cancel";
  return std::nullopt;
}

int run(const Options& o) {
  std::optional<TempDir> tmp;
  fs::path dir;
  if (o.keep.empty()) {
    tmp.emplace();
    dir = tmp->path;
  } else {
    dir = o.keep;
    fs::create_directories(dir);
  }
  const json cfg = robot_sim_config(dir, o.build);
  const std::string checkoutd = o.build + "/bin/checkoutd";
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<int> kill_ms(0, o.max_kill_ms);
  std::vector<std::string> failures;
  int acked_items = 0, acked_bagged = 0, finished_before_kill = 0, finishes = 0;
  std::optional<Acked> last;
  const auto t0 = Clock::now();

  for (int k = 1; k <= o.kills + 1; ++k) {
    CheckoutdProcess p(dir, cfg, {}, checkoutd);
    const Http c{p.endpoint};
    std::vector<std::string> bad;
    const bool finish =
        k > o.kills || (o.finish_every > 0 && k > 1 && (k - 1) % o.finish_every == 0);
    try {
      if (last) {
        bad = check_acked(c, *last);
        for (const std::string& b : check_no_double_charge(c)) bad.push_back(b);
        const json lanes = c.get("/v1/lanes").json();
        for (const json& l : lanes["lanes"])
          if (l.value("state", "") != "idle")
            bad.push_back("lane " + l.value("name", "") + " is " + l.value("state", ""));
      }
      if (finish) {
        Acked f;
        if (auto e = run_to_end(p, c, 9000 + k, "finish-" + std::to_string(k), f))
          bad.push_back(*e);
        else
          ++finishes;
      }
    } catch (const std::exception& e) {
      bad.push_back(std::string("after restart: ") + e.what());
    }
    for (const std::string& b : bad) failures.push_back("kill " + std::to_string(k - 1) + ": " + b);
    if (k > o.kills) {
      std::printf("final restart: %s\n", bad.empty() ? "ok" : "FAILED");
      break;
    }

    Acked a;
    const std::string key = "kill-" + std::to_string(o.seed) + "-" + std::to_string(k);
    const Reply r = start(c, o.scenario, o.seed * 1000 + k, key);
    if (r.status != 202) {
      failures.push_back("kill " + std::to_string(k) + ": start answered " +
                         std::to_string(r.status) + " " + r.body);
      std::printf("kill %3d: start answered %u\n", k, r.status);
      p.kill(SIGKILL);
      last.reset();
      continue;
    }
    a.id = r.json()["id"];
    const int delay = kill_ms(rng);
    const auto deadline = Clock::now() + std::chrono::milliseconds(delay);
    try {
      follow(p.endpoint, a, deadline);
    } catch (const std::exception& e) {
      failures.push_back("kill " + std::to_string(k) + ": stream: " + e.what());
    }
    std::this_thread::sleep_until(deadline);
    p.kill(SIGKILL);
    acked_items += static_cast<int>(a.added.size());
    acked_bagged += static_cast<int>(a.bagged.size());
    finished_before_kill += a.terminal;

    const std::string integrity = integrity_check(dir / "ledger.db");
    if (integrity != "ok")
      failures.push_back("kill " + std::to_string(k) + ": integrity_check: " + integrity);
    std::printf(
        "kill %3d at %5d ms: %s, %3d events, %zu items acked (%zu bagged)%s, integrity %s, %.0f "
        "s\n",
        k, delay, a.id.c_str(), a.events, a.added.size(), a.bagged.size(),
        a.terminal ? ", had ended" : "", integrity.c_str(),
        std::chrono::duration<double>(Clock::now() - t0).count());
    std::fflush(stdout);
    last = a;
  }

  std::printf(
      "\n%d kills (seed %u, scenario %s, kill delay uniform 0..%d ms): %d items and %d bagged "
      "events "
      "acknowledged before a kill, %d checkouts ended before their kill, %d checkouts run to their "
      "end "
      "after a restart, %.0f s\n",
      o.kills, o.seed, o.scenario.c_str(), o.max_kill_ms, acked_items, acked_bagged,
      finished_before_kill, finishes, std::chrono::duration<double>(Clock::now() - t0).count());
  for (const std::string& f : failures) std::printf("FAIL %s\n", f.c_str());
  std::printf("%s: %zu failures\n", failures.empty() ? "PASS" : "FAIL", failures.size());
  return failures.empty() ? 0 : 1;
}

}  // namespace
}  // namespace checkout::integration

int main(int argc, char** argv) {
  checkout::integration::Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--kills")
        o.kills = std::stoi(value());
      else if (a == "--seed")
        o.seed = static_cast<unsigned>(std::stoul(value()));
      else if (a == "--scenario")
        o.scenario = value();
      else if (a == "--max-kill-ms")
        o.max_kill_ms = std::stoi(value());
      else if (a == "--finish-every")
        o.finish_every = std::stoi(value());
      else if (a == "--keep")
        o.keep = value();
      else if (a == "--build")
        o.build = value();
      else
        throw std::invalid_argument("unknown option " + a);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "checkout-kill-test: %s\n", e.what());
      return 2;
    }
  }
  try {
    return checkout::integration::run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "checkout-kill-test: %s\n", e.what());
    return 3;
  }
}
