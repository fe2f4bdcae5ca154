// WebSocket streams over loopback: replay + live without gaps or duplicates,
// resume, gap repair, lane streams, auth, slow clients, shutdown.

#include <gtest/gtest.h>

#include "server/http/server_fixture.h"

namespace checkout::http::testing {
namespace {

using bhttp::verb;
using nlohmann::json;

std::string start_checkout(ServerFixture& f, const std::string& lane = "lane-1") {
  Client c = f.client();
  Reply r = c.request(verb::post, "/v1/checkouts", kPosToken, json{{"lane", lane}}.dump(),
                      {{"Idempotency-Key", "key-" + lane + std::to_string(std::rand())}});
  EXPECT_EQ(r.status, 202u) << r.body;
  return r.json()["id"];
}

// Reads messages until `count` arrived; returns their seqs.
std::vector<std::int64_t> read_seqs(WsClient& ws, std::size_t count) {
  std::vector<std::int64_t> seqs;
  while (seqs.size() < count) {
    auto m = ws.next();
    if (!m) break;
    seqs.push_back((*m)["seq"]);
  }
  return seqs;
}

std::vector<std::int64_t> range(std::int64_t from, std::int64_t to) {
  std::vector<std::int64_t> v;
  for (std::int64_t i = from; i <= to; ++i) v.push_back(i);
  return v;
}

TEST(WebSocket, ReplaysAfterSeqThenLiveThenClosesAfterTerminal) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  for (int i = 0; i < 3; ++i) f.backend->append(id, "scan.view", {{"view", i}});
  WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=1", kReadToken);
  ASSERT_FALSE(ws.refused) << ws.handshake_status;
  EXPECT_EQ(read_seqs(ws, 2), range(2, 3));
  f.backend->append(id, "grasp.planned", {{"artifact", "grasp-0001.png"}});
  auto m = ws.next();
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["seq"], 4);
  EXPECT_EQ((*m)["type"], "grasp.planned");
  EXPECT_EQ((*m)["lane"], "lane-1");
  EXPECT_EQ((*m)["artifact_url"], "/v1/checkouts/" + id + "/artifacts/grasp-0001.png");
  f.backend->append(id, "checkout.state", {{"state", "completed"}});
  m = ws.next();
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["terminal"], true);
  EXPECT_FALSE(ws.next());
  EXPECT_EQ(ws.close_code, 1000);
}

TEST(WebSocket, StreamOfAFinishedCheckoutReplaysAndCloses) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  f.backend->append(id, "checkout.state", {{"state", "completed"}});
  WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=1", kReadToken);
  EXPECT_FALSE(ws.next());  // nothing after seq 1, and nothing will come
  EXPECT_EQ(ws.close_code, 1000);
}

TEST(WebSocket, ReconnectWithAfterSeqWhileEventsFlowHasNoGapNoDuplicate) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  std::atomic<bool> done{false};
  constexpr int kEvents = 600;
  auto writer = std::async(std::launch::async, [&] {
    for (int i = 0; i < kEvents; ++i) {
      f.backend->append(id, "scan.view", {{"view", i}});
      if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    f.backend->append(id, "checkout.state", {{"state", "completed"}});
    done = true;
  });
  std::vector<std::int64_t> seen;
  int connections = 0;
  while (true) {
    const std::int64_t after = seen.empty() ? 0 : seen.back();
    WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=" + std::to_string(after) +
                                "&access_token=" + kReadToken);
    ASSERT_FALSE(ws.refused);
    ++connections;
    bool finished = false;
    for (int n = 0; n < 37; ++n) {  // drop the connection every 37 messages
      auto m = ws.next();
      if (!m) {
        finished = true;
        break;
      }
      seen.push_back((*m)["seq"]);
    }
    if (finished) break;
    ws.drop();
  }
  writer.get();
  EXPECT_EQ(seen, range(1, kEvents + 1)) << "after " << connections << " connections";
  EXPECT_GT(connections, 5);
}

TEST(WebSocket, AMissedAnnouncementIsRepairedFromTheLedger) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  f.backend->append(id, "a");
  EXPECT_EQ(read_seqs(ws, 1), range(1, 1));
  f.backend->silent = true;  // durable, never announced
  f.backend->append(id, "b");
  f.backend->append(id, "c");
  f.backend->silent = false;
  f.backend->append(id, "d");
  EXPECT_EQ(read_seqs(ws, 3), range(2, 4));
}

TEST(WebSocket, LaneStreamReplaysTheActiveCheckoutAndFollowsTheNext) {
  ServerFixture f;
  const std::string first = start_checkout(f);
  f.backend->append(first, "x");
  f.backend->append(first, "y");
  WsClient ws(f.endpoint, "/v1/lanes/lane-1/stream", kReadToken);
  ASSERT_FALSE(ws.refused);
  EXPECT_EQ(read_seqs(ws, 2), range(1, 2));
  f.backend->append(first, "checkout.state", {{"state", "completed"}});
  auto end = ws.next();
  ASSERT_TRUE(end);
  EXPECT_EQ((*end)["terminal"], true);
  const std::string second = start_checkout(f);
  f.backend->append(second, "x");
  auto m = ws.next();  // a lane stream stays open across checkouts
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["checkout_id"], second);
  EXPECT_EQ((*m)["seq"], 1);
  // Other lanes are not on this stream.
  const std::string other = start_checkout(f, "lane-2");
  f.backend->append(other, "x");
  f.backend->append(second, "z");
  m = ws.next();
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["checkout_id"], second);
}

TEST(WebSocket, UpgradeNeedsATokenAndAnExistingTarget) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  WsClient none(f.endpoint, "/v1/checkouts/" + id + "/stream");
  EXPECT_TRUE(none.refused);
  EXPECT_EQ(none.handshake_status, 401u);
  WsClient bad(f.endpoint, "/v1/checkouts/" + id + "/stream?access_token=nope-nope-nope-nope");
  EXPECT_EQ(bad.handshake_status, 401u);
  WsClient missing(f.endpoint, "/v1/checkouts/nope/stream", kReadToken);
  EXPECT_EQ(missing.handshake_status, 404u);
  WsClient lane(f.endpoint, "/v1/lanes/lane-9/stream", kReadToken);
  EXPECT_EQ(lane.handshake_status, 404u);
  WsClient elsewhere(f.endpoint, "/v1/health", kReadToken);
  EXPECT_EQ(elsewhere.handshake_status, 404u);
  WsClient bad_seq(f.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=x", kReadToken);
  EXPECT_EQ(bad_seq.handshake_status, 400u);
  WsClient good(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  EXPECT_FALSE(good.refused);
  const std::string m = f.client().get("/metrics").body;
  EXPECT_NE(m.find("route=\"/v1/checkouts/{id}/stream\",status=\"401\"} 2"), std::string::npos) << m;
  EXPECT_NE(m.find("route=\"/v1/checkouts/{id}/stream\",status=\"101\"} 1"), std::string::npos) << m;
}

TEST(WebSocket, ASlowClientIsDroppedAndTheWriterNeverWaits) {
  ServerConfig cfg = test_config();
  cfg.limits.websocket_queue_events = 16;
  cfg.limits.write_timeout = std::chrono::milliseconds(500);
  ServerFixture f(cfg);
  const std::string id = start_checkout(f);
  WsClient slow(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  WsClient fast(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  ASSERT_FALSE(slow.refused);
  const std::string big(32 * 1024, 'x');
  std::vector<std::int64_t> fast_seen;
  for (int i = 0; i < 400; ++i) {
    f.backend->append(id, "scan.view", {{"blob", big}});  // the "runner": must never block
    while (fast_seen.size() < static_cast<std::size_t>(i + 1)) {
      auto m = fast.next();
      ASSERT_TRUE(m);
      fast_seen.push_back((*m)["seq"]);
    }
  }
  EXPECT_EQ(fast_seen, range(1, 400));
  // The slow one gets what was queued, then a 1013 close (or a cut connection).
  std::int64_t last = 0;
  while (auto m = slow.next(std::chrono::seconds(5))) last = (*m)["seq"];
  EXPECT_LT(last, 400);
  EXPECT_TRUE(slow.close_code == 1013 || !slow.error.empty()) << slow.close_code;
  const std::string metrics = f.client().get("/metrics").body;
  EXPECT_NE(metrics.find("checkoutd_websocket_clients_dropped_total 1"), std::string::npos) << metrics;
  // And it can resume where it was.
  WsClient again(f.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=" + std::to_string(last), kReadToken);
  EXPECT_EQ(read_seqs(again, 400 - last), range(last + 1, 400));
}

TEST(WebSocket, ServerStopSendsGoingAway) {
  ServerFixture f;
  const std::string id = start_checkout(f);
  WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  f.backend->append(id, "a");
  ASSERT_EQ(read_seqs(ws, 1), range(1, 1));
  auto stopped = std::async(std::launch::async, [&] { return f.stop(); });
  EXPECT_FALSE(ws.next());
  EXPECT_EQ(ws.close_code, 1001);
  EXPECT_TRUE(stopped.get());
  EXPECT_EQ(f.backend->subscriber_count(), 0u);
}

TEST(WebSocket, OversizeClientMessageClosesTheStream) {
  ServerConfig cfg = test_config();
  cfg.limits.websocket_message_bytes = 256;
  ServerFixture f(cfg);
  const std::string id = start_checkout(f);
  WsClient ws(f.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  ws.stream().text(true);
  ws.stream().write(asio::buffer(std::string(1024, 'a')));
  EXPECT_FALSE(ws.next());
  EXPECT_EQ(ws.close_code, 1009);  // message too big
  for (int i = 0; i < 100 && f.backend->subscriber_count() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(f.backend->subscriber_count(), 0u);
}

}  // namespace
}  // namespace checkout::http::testing
