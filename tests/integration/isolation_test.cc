// checkoutd as a process with isolated plugins that crash, hang and answer
// garbage (issue 13, finding 2): per plugin kind, each misbehaving lane's
// checkout ends in needs_attention after its bounded, retried faults, while
// another lane completes a checkout and /v1/health answers throughout. Cancel
// and SIGTERM kill a hung worker rather than abandon the lane.

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include "integration/api_steps.h"
#include "integration/checkoutd_process.h"
#include "server/http/test_client.h"

namespace checkout::integration {
namespace {

using http::testing::Client;
using http::testing::Reply;
using nlohmann::json;
namespace bhttp = boost::beast::http;

const json kItems = json::array({{{"gtin", "05012345678900"}}});


// The role's plugin, isolated, misbehaving in `op` as `how`; its deadline for
// `op` short (the hang sleeps an hour). The driver's items are in its create
// config, so that a restarted worker has the same table.
json misbehaving(const std::string& role, const std::string& op, const std::string& how) {
  const std::map<std::string, std::string> fake{{"robot_driver", "fake_robot"},
                                                {"grasp_planner", "fake_planner"},
                                                {"barcode_reader", "fake_reader"}};
  json config = {{"misbehave", {{"op", op}, {"how", how}}}};
  if (role == "robot_driver") config["items"] = kItems;
  return {{"name", fake.at(role)},
          {"config", config},
          {"process", "isolated"},
          {"timeout_ms", {{op, 400}}}};
}

// Four lanes: three with `role` crashing, hanging and answering garbage in `op`,
// one well-behaved.
json config_for(const fs::path& dir, const std::string& role, const std::string& op) {
  json cfg = fake_config(dir);
  cfg["plugins"]["robot_driver"]["config"]["items"] = kItems;
  cfg["plugins"]["barcode_reader"]["process"] = "isolated";
  cfg["lanes"] = json::array({{{"name", "good"}}});
  for (const char* how : {"crash", "hang", "garbage"})
    cfg["lanes"].push_back({{"name", how}, {role, misbehaving(role, op, how)}});
  return cfg;
}

struct Expect {
  std::string role, op, failure_kind;
};

class Misbehaving : public ::testing::TestWithParam<Expect> {};

TEST_P(Misbehaving, EachCheckoutNeedsAttentionWhileAnotherLaneCompletesAndHealthAnswers) {
  const Expect e = GetParam();
  TempDir dir;
  CheckoutdProcess p(dir.path, config_for(dir.path, e.role, e.op));
  Client c(p.endpoint);
  // Health is polled on its own connection for as long as the checkouts run.
  std::atomic<bool> done{false};
  std::atomic<int> health_ok{0}, health_other{0};
  std::thread prober([&] {
    Client h(p.endpoint);
    while (!done) {
      try {
        (h.get("/v1/health").status == 200 ? health_ok : health_other)++;
      } catch (const std::exception&) {
        health_other++;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  std::map<std::string, std::string> ids;
  for (const char* l : {"crash", "hang", "garbage"}) {
    const Reply r = start(c, {{"lane", l}}, std::string("bad-") + l);
    ASSERT_EQ(r.status, 202u) << r.body;
    ids[l] = r.json()["id"];
  }
  const Reply good = start(c, {{"lane", "good"}}, "good-1");
  ASSERT_EQ(good.status, 202u) << good.body;
  EXPECT_EQ(wait_state(c, good.json()["id"], {"completed", "aborted", "needs_attention"})["state"],
            "completed");

  const std::map<std::string, std::string> cause{
      {"crash", "crashed with signal 11"},
      {"hang", "did not answer " + e.op + " within 400 ms"},
      {"garbage", "answered garbage"}};
  for (const auto& [how, id] : ids) {
    SCOPED_TRACE(how);
    const json co = wait_state(c, id, {"needs_attention", "completed", "aborted", "canceled"});
    ASSERT_EQ(co["state"], "needs_attention") << co.dump();
    // The fault was retried (recorded without a person) before the bound asked for one.
    int retried = 0;
    bool named = false;
    for (const auto& f : co["failures"]) {
      if (f["kind"] != e.failure_kind) continue;
      const std::string m = f["message"];
      named |= m.find("." + e.op + ": worker ") != std::string::npos &&
               m.find(cause.at(how)) != std::string::npos;
      retried += f["needs_person"] == false;
    }
    EXPECT_TRUE(named) << co["failures"].dump();
    EXPECT_GE(retried, 1) << co["failures"].dump();
    // The lane is in service: the person cancels, the lane is idle again.
    EXPECT_EQ(c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken).status,
              202u);
    EXPECT_EQ(wait_state(c, id, {"canceled", "aborted"})["state"], "canceled");
    EXPECT_NE(lane(c, how)["state"], "fault");
  }
  // And the good lane takes another checkout after all that.
  const Reply again = start(c, {{"lane", "good"}}, "good-2");
  ASSERT_EQ(again.status, 202u) << again.body;
  EXPECT_EQ(wait_state(c, again.json()["id"], {"completed", "aborted", "needs_attention"})["state"],
            "completed");
  // /v1/plugins says where each plugin runs: the barcode reader was configured
  // isolated on every lane, the misbehaving role's fake is isolated too.
  int readers = 0, readers_isolated = 0;
  bool misbehaving_listed = false;
  const json plugins = c.get("/v1/plugins", kReadToken).json()["plugins"];
  for (const json& pl : plugins) {
    if (pl["process"].is_null()) continue;  // installed, used by no lane
    if (pl["kind"] == "barcode_reader") {
      readers++;
      readers_isolated += pl["process"] == "isolated";
    }
    misbehaving_listed |= pl["kind"] == e.role &&
                          pl["name"] == misbehaving(e.role, e.op, "crash")["name"] &&
                          pl["process"] == "isolated" && pl["loaded"] == true;
  }
  EXPECT_GE(readers, 1) << plugins.dump();
  EXPECT_EQ(readers_isolated, readers) << plugins.dump();
  EXPECT_TRUE(misbehaving_listed) << plugins.dump();
  done = true;
  prober.join();
  EXPECT_GT(health_ok.load(), 0);
  EXPECT_EQ(health_other.load(), 0);
  EXPECT_EQ(p.stop(), 0) << p.log_text();
}

INSTANTIATE_TEST_SUITE_P(EveryKind, Misbehaving,
                         ::testing::Values(Expect{"robot_driver", "execute_grasp", "driver_fault"},
                                           Expect{"grasp_planner", "plan", "plugin_error"},
                                           Expect{"barcode_reader", "read", "plugin_error"}),
                         [](const auto& info) { return info.param.role; });

// Waits (bounded: 30 s) until the checkout has planned a grasp.
bool wait_planned(Client& c, const std::string& id) {
  for (int i = 0; i < 600; ++i) {
    const json events = c.get("/v1/checkouts/" + id + "/events", kReadToken).json();
    for (const auto& ev : events["events"])
      if (ev["type"] == "grasp.planned") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// A lane whose isolated driver hangs with a deadline far away.
json hung_config(const fs::path& dir) {
  json cfg = fake_config(dir);
  cfg["limits"]["cancel_grace_ms"] = 500;
  json hung = misbehaving("robot_driver", "execute_grasp", "hang");
  hung["timeout_ms"] = {{"execute_grasp", 3600000}};
  cfg["lanes"] = json::array({{{"name", "lane-1"}, {"robot_driver", hung}}, {{"name", "lane-2"}}});
  return cfg;
}

// Issue 13 "cancel always finishes": out of process the hung call is killed,
// not abandoned; the checkout is canceled and the lane stays in service.
TEST(CheckoutdIsolation, CancelOfAHungIsolatedCallKillsTheWorkerAndTheLaneServes) {
  TempDir dir;
  CheckoutdProcess p(dir.path, hung_config(dir.path));
  Client c(p.endpoint);
  Reply r = start(c, {{"lane", "lane-1"}}, "hung-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  const std::string id = r.json()["id"];
  ASSERT_TRUE(wait_planned(c, id));  // the hang is in execute_grasp
  EXPECT_EQ(c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken).status,
            202u);
  const json co = wait_state(c, id, {"canceled", "aborted", "completed"});
  EXPECT_EQ(co["state"], "canceled") << co.dump();
  bool killed = false;
  for (const auto& f : co["failures"]) {
    const std::string m = f["message"];
    killed |= m.find("the checkout was canceled") != std::string::npos;
    EXPECT_NE(f["kind"], "plugin_hung") << "the lane was abandoned, not its worker killed";
  }
  EXPECT_TRUE(killed) << co["failures"].dump();
  EXPECT_EQ(lane(c, "lane-1")["state"], "idle");
  EXPECT_EQ(start(c, {{"lane", "lane-1"}}, "hung-2").status, 202u)
      << "the lane is still in service";
  // SIGTERM with that second hung call: the worker is killed, checkoutd exits 0.
  EXPECT_EQ(p.stop(), 0) << p.log_text();
}

// The checkout-plugin-worker processes started by `parent` (their argv[3]).
std::vector<pid_t> workers_of(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline");
    std::vector<std::string> argv;
    for (std::string a; std::getline(in, a, '\0');) argv.push_back(a);
    if (argv.size() == 4 && argv[0].ends_with("checkout-plugin-worker") &&
        argv[3] == std::to_string(parent))
      out.push_back(std::stoi(name));
  }
  return out;
}

// PR_SET_PDEATHSIG: a checkoutd killed outright leaves no plugin running, not
// even one stuck in a call (an idle worker ends at the socket's EOF anyway).
TEST(CheckoutdIsolation, WorkersDieWithAKilledCheckoutd) {
  TempDir dir;
  CheckoutdProcess p(dir.path, hung_config(dir.path));
  Client c(p.endpoint);
  const pid_t server = p.pid();
  EXPECT_EQ(workers_of(server).size(), 4u) << "two lanes, each an isolated driver and planner";
  const Reply r = start(c, {{"lane", "lane-1"}}, "hung-kill");
  ASSERT_EQ(r.status, 202u) << r.body;
  ASSERT_TRUE(wait_planned(c, r.json()["id"]));  // lane-1's driver now sleeps in execute_grasp
  p.kill(SIGKILL);
  for (int i = 0; i < 200 && !workers_of(server).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(workers_of(server).empty());
}

}  // namespace
}  // namespace checkout::integration
