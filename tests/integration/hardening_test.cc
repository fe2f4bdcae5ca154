// checkoutd as a process under the attacks of issue 13 that need the whole
// server: a hung plugin call, a read-only ledger, a full disk, faulted lanes,
// artifacts that cannot be written.

#include <sys/stat.h>

#include <optional>

#include <gtest/gtest.h>

#include "integration/api_steps.h"
#include "integration/checkoutd_process.h"
#include "server/http/test_client.h"

namespace checkout::integration {
namespace {

using http::testing::Client;
using http::testing::Reply;
using nlohmann::json;
namespace bhttp = boost::beast::http;

// A config whose cancel grace is short, so a hung call is given up quickly. The
// driver runs in process: an isolated one's worker would be killed instead
// (isolation_test.cc), and this is the bound for what cannot be killed.
json hung_config(const fs::path& dir) {
  json cfg = fake_config(dir);
  cfg["limits"]["cancel_grace_ms"] = 500;
  cfg["plugins"]["robot_driver"]["process"] = "in_process";
  return cfg;
}

// A scene whose every driver call sleeps an hour: a hung plugin call.
json hung_scene() { return {{"delay_ms", 3600 * 1000}, {"items", {item("05012345678900")}}}; }

// Finding 4: cancel answered 202 and the checkout stayed canceling, the lane busy
// for ever. Now the call is abandoned after the grace: the checkout ends aborted
// with a failure for a person, the lane is out of service, the others serve.
TEST(CheckoutdHardening, CancelOfAHungPluginCallFinishesAndOtherLanesServe) {
  TempDir dir;
  CheckoutdProcess p(dir.path, hung_config(dir.path));
  Client c(p.endpoint);
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", hung_scene()}}, "hung-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  const std::string id = r.json()["id"];
  ASSERT_EQ(wait_state(c, id, {"executing"})["state"], "executing");
  EXPECT_EQ(c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken).status,
            202u);
  const json co = wait_state(c, id, {"aborted", "canceled", "completed"});
  EXPECT_EQ(co["state"], "aborted") << co.dump();
  bool hung_failure = false;
  for (const auto& f : co["failures"])
    hung_failure |= f["kind"] == "plugin_hung" && f["needs_person"] == true;
  EXPECT_TRUE(hung_failure) << co["failures"].dump();
  EXPECT_EQ(lane(c, "lane-1")["state"], "fault");
  EXPECT_EQ(start(c, {{"lane", "lane-1"}}, "hung-2").status, 409u)
      << "an abandoned lane takes no checkout";
  // The other lane is untouched.
  r = start(c, {{"lane", "lane-2"}, {"scene", {{"items", {item("05012345678900")}}}}},
            "other-lane");
  ASSERT_EQ(r.status, 202u) << r.body;
  EXPECT_EQ(wait_state(c, r.json()["id"], {"completed", "aborted"})["state"], "completed");
  // And the process still stops.
  EXPECT_EQ(p.stop(), 0) << p.log_text();
}

// Finding 4: SIGTERM closed the port but the process never exited.
TEST(CheckoutdHardening, SigtermWithAHungPluginCallExits) {
  TempDir dir;
  const json cfg = hung_config(dir.path);
  std::string id;
  {
    CheckoutdProcess p(dir.path, cfg);
    Client c(p.endpoint);
    Reply r = start(c, {{"lane", "lane-1"}, {"scene", hung_scene()}}, "hung-term");
    ASSERT_EQ(r.status, 202u) << r.body;
    id = r.json()["id"];
    ASSERT_EQ(wait_state(c, id, {"executing"})["state"], "executing");
    // stop() sends SIGTERM and waits 20 s before SIGKILL (exit status 137).
    EXPECT_EQ(p.stop(), 0) << p.log_text();
  }
  CheckoutdProcess again(dir.path, cfg);
  Client c(again.endpoint);
  const json co = c.get("/v1/checkouts/" + id, kReadToken).json();
  EXPECT_EQ(co["state"], "aborted");
  bool hung_failure = false;
  for (const auto& f : co["failures"]) hung_failure |= f["kind"] == "plugin_hung";
  EXPECT_TRUE(hung_failure) << co["failures"].dump();
}

// Finding 3: a read-only ledger was opened read-only without a word, every
// write failing later. Now checkoutd refuses to start with exit 3 (which the unit
// does not restart on) and says why.
TEST(CheckoutdHardening, ReadOnlyLedgerRefusesToStartWithExit3) {
  TempDir dir;
  const json cfg = fake_config(dir.path);
  {
    CheckoutdProcess p(dir.path, cfg);  // creates the ledger
    ASSERT_EQ(p.stop(), 0);
  }
  ::chmod((dir.path / "ledger.db").c_str(), 0444);
  ::chmod(dir.path.c_str(), 0755);
  ::chmod((dir.path / "checkoutd.json").c_str(), 0644);
  // root writes any file: run as nobody then.
  std::vector<std::string> wrapper;
  if (::geteuid() == 0)
    wrapper = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"};
  std::optional<CheckoutdProcess> p;
  try {
    p.emplace(dir.path, cfg, wrapper);
  } catch (const std::runtime_error&) {
    // Did not start: expected. The log says why.
  }
  if (p) FAIL() << "checkoutd served a read-only ledger";
  std::ifstream in(dir.path / "checkoutd.log");
  const std::string log(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(log.find("read-only"), std::string::npos) << log;
}

// Finding 3: with a full disk, closing the checkouts a crash left unfinished
// threw outside any handler at start-up (abort, exit 134, a crash loop under
// Restart=on-failure). Now it serves: health 503 says the ledger cannot be
// written, a new checkout is 503 (finding 5: was 500), reads still work.
TEST(CheckoutdHardening, FullDiskAtStartServesWithHealth503) {
  TempDir dir;
  json cfg = fake_config(dir.path);
  // The full disk below is `ulimit -f`, which also refuses to grow the memfd
  // isolated plugins pass frames through (a real full disk does not: a memfd is
  // memory); plugins in process keep this test about the ledger.
  cfg["plugins"]["robot_driver"]["process"] = "in_process";
  cfg["plugins"]["grasp_planner"]["process"] = "in_process";
  std::string id;
  {
    CheckoutdProcess p(dir.path, cfg);
    Client c(p.endpoint);
    Reply r = start(c, {{"lane", "lane-1"}, {"scene", hung_scene()}}, "before-full");
    ASSERT_EQ(r.status, 202u);
    id = r.json()["id"];
    ASSERT_EQ(wait_state(c, id, {"executing"})["state"], "executing");
    p.kill(SIGKILL);  // leaves it unfinished
  }
  // No ledger file may grow: what a full disk looks like to SQLite (writes into
  // allocated space succeed, growing a file fails with EFBIG, as with ENOSPC).
  std::uintmax_t largest = 0;
  for (const char* f : {"ledger.db", "ledger.db-wal", "ledger.db-shm"}) {
    std::error_code ec;
    const auto n = fs::file_size(dir.path / f, ec);
    if (!ec) largest = std::max(largest, n);
  }
  const std::string blocks = std::to_string(largest / 512);
  CheckoutdProcess p(
      dir.path, cfg,
      {"/bin/sh", "-c", "trap '' XFSZ; ulimit -f " + blocks + "; exec \"$0\" \"$@\""});
  Client c(p.endpoint);
  const Reply h = c.get("/v1/health");
  EXPECT_EQ(h.status, 503u) << h.body;
  EXPECT_EQ(h.json()["ledger"]["writable"], false) << h.body;
  EXPECT_FALSE(h.json()["problems"].empty());
  EXPECT_EQ(c.get("/v1/checkouts/" + id, kReadToken).json()["state"], "executing")
      << "not closed yet, but readable";
  const Reply r = start(c, {{"lane", "lane-2"}, {"scene", {{"items", {item("05012345678900")}}}}},
                        "while-full");
  EXPECT_EQ(r.status, 503u) << r.body;
  EXPECT_EQ(r.problem(), "unavailable");
}

// Finding 5: health said 200 "ok" with every lane faulted.
TEST(CheckoutdHardening, EveryLaneFaultedMakesHealth503) {
  TempDir dir;
  json cfg = fake_config(dir.path);
  cfg["plugins"]["robot_driver"] = {{"name", "no_such_driver"}, {"config", json::object()}};
  CheckoutdProcess p(dir.path, cfg);
  Client c(p.endpoint);
  const Reply h = c.get("/v1/health");
  EXPECT_EQ(h.status, 503u) << h.body;
  EXPECT_NE(h.body.find("every lane is out of service"), std::string::npos) << h.body;
}

// Finding 16: artifacts that cannot be written aborted the checkout with the
// item in the hand; the artifact name "." answered 200; who started a checkout
// was not recorded.
TEST(CheckoutdHardening, ArtifactFailuresDoNotAbortAndDotIsNoArtifact) {
  TempDir dir;
  json cfg = fake_config(dir.path);
  std::ofstream(dir.path / "not-a-folder") << "x";
  cfg["artifacts_dir"] = (dir.path / "not-a-folder" / "artifacts").string();
  CheckoutdProcess p(dir.path, cfg);
  Client c(p.endpoint);
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", {{"items", {item("05012345678900")}}}}},
                  "no-artifacts");
  ASSERT_EQ(r.status, 202u);
  const std::string id = r.json()["id"];
  EXPECT_EQ(r.json()["started_by"], "pos-1");
  const json co = wait_state(c, id, {"completed", "aborted"});
  EXPECT_EQ(co["state"], "completed") << co.dump();
  EXPECT_EQ(co["items"].size(), 1u);
  EXPECT_EQ(c.get("/v1/checkouts/" + id + "/artifacts/.", kReadToken).status, 404u);
  EXPECT_EQ(c.get("/v1/checkouts/" + id + "/artifacts/..", kReadToken).status, 404u);
}

}  // namespace
}  // namespace checkout::integration
