// checkoutd as a process, over real HTTP and WebSocket on loopback, with the
// scripted fake plugins: whole checkouts, cancel, idempotency, busy lanes,
// auth, bad requests, stream resume, crash recovery, graceful stop.

#include <future>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "integration/api_steps.h"
#include "integration/checkoutd_process.h"
#include "server/http/test_client.h"

namespace checkout::integration {
namespace {

using http::testing::Client;
using http::testing::Reply;
using http::testing::WsClient;
using nlohmann::json;
namespace bhttp = boost::beast::http;

struct Server {
  Server() : dir(), proc(dir.path, fake_config(dir.path)) {}
  TempDir dir;
  CheckoutdProcess proc;
  Client client() { return Client(proc.endpoint); }
};

TEST(Checkoutd, WholeCheckoutWithARegraspASlipAndAnUnreadableItem) {
  Server s;
  Client c = s.client();
  const json scene = {{"delay_ms", 2},
                      {"items",
                       {item("05012345678900"),
                        item("04006381333931", {{"readable_after_regrasps", 1}}),
                        item("08712345678906", {{"lifts", {"slipped"}}}),
                        item("05901234123457", {{"read_views", json::array()}})}}};
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", scene}}, "whole-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  const std::string id = r.json()["id"];
  EXPECT_EQ(r.header(bhttp::field::location), "/v1/checkouts/" + id);

  // Follow it live from the start; the stream says when a person is needed.
  WsClient ws(s.proc.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  ASSERT_FALSE(ws.refused) << ws.handshake_status;
  std::vector<json> events;
  std::int64_t expect_seq = 1;
  while (auto m = ws.next(std::chrono::seconds(30))) {
    EXPECT_EQ((*m)["seq"], expect_seq++);
    events.push_back(*m);
    if ((*m)["type"] == "checkout.state" && (*m)["payload"]["state"] == "needs_attention") break;
  }
  ASSERT_FALSE(events.empty());
  ASSERT_EQ(events.back()["payload"]["state"], "needs_attention") << s.proc.log_text();

  json co = c.get("/v1/checkouts/" + id, kReadToken).json();
  EXPECT_EQ(co["state"], "needs_attention");
  ASSERT_EQ(co["items"].size(), 3u) << co.dump(1);
  EXPECT_EQ(co["items"][0]["gtin14"], "05012345678900");
  EXPECT_EQ(co["items"][0]["name"], "Tea 80 bags");
  EXPECT_EQ(co["items"][1]["gtin14"], "04006381333931");
  EXPECT_EQ(co["items"][2]["gtin14"], "08712345678906");
  EXPECT_EQ(co["totals"]["total_cents"], 349 + 99 + 215);
  int slips = 0, unread = 0, needs_person = 0, placed_back = 0, overlays = 0, crops = 0;
  for (const auto& f : co["failures"]) {
    if (f["kind"] == "slipped") ++slips;
    if (f["kind"] == "barcode_not_found") ++unread;
    if (f["needs_person"] == true) ++needs_person;
  }
  for (const auto& e : events) {
    if (e["type"] == "item.placed_back") ++placed_back;
  }
  for (const auto& a : co["artifacts"]) {
    if (a["kind"] == "grasp_overlay") ++overlays;
    if (a["kind"] == "barcode_crop") ++crops;
  }
  EXPECT_EQ(slips, 1);
  EXPECT_GE(unread, 1);
  EXPECT_EQ(needs_person, 1);
  EXPECT_GE(placed_back, 2);  // one regrasp that then read, one for the unreadable item
  EXPECT_EQ(crops, 3);
  EXPECT_GE(overlays, 4);
  // Artifacts by URL are PNGs.
  ASSERT_FALSE(co["artifacts"].empty());
  Reply png = c.get(co["artifacts"][0]["url"], kReadToken);
  EXPECT_EQ(png.status, 200u);
  EXPECT_EQ(png.header(bhttp::field::content_type), "image/png");
  EXPECT_EQ(png.body.substr(1, 3), "PNG");

  json lanes = c.get("/v1/lanes", kReadToken).json();
  EXPECT_EQ(lanes["lanes"][0]["state"], "needs_attention");
  json failures = c.get("/v1/ledger/failures?needs_person=true&checkout_id=" + id, kReadToken).json();
  EXPECT_EQ(failures["failures"].size(), 1u);

  // A person gives up on the last item: cancel ends it, items kept.
  EXPECT_EQ(c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken).status, 202u);
  while (auto m = ws.next(std::chrono::seconds(30))) {
    EXPECT_EQ((*m)["seq"], expect_seq++);
    if ((*m)["terminal"] == true) {
      EXPECT_EQ((*m)["payload"]["state"], "canceled");
    }
  }
  EXPECT_EQ(ws.close_code, 1000);
  co = c.get("/v1/checkouts/" + id, kReadToken).json();
  EXPECT_EQ(co["state"], "canceled");
  EXPECT_EQ(co["items"].size(), 3u);
  json receipt = c.get("/v1/checkouts/" + id + "/receipt", kReadToken).json();
  EXPECT_EQ(receipt["lines"].size(), 3u);
  EXPECT_EQ(receipt["total_cents"], 663);
  EXPECT_EQ(c.get("/v1/ledger/items?checkout_id=" + id, kReadToken).json()["items"].size(), 3u);
  EXPECT_EQ(c.get("/v1/checkouts?state=canceled", kReadToken).json()["checkouts"].size(), 1u);
  EXPECT_NE(c.get("/metrics").body.find("checkoutd_http_requests_total"), std::string::npos);
}

TEST(Checkoutd, CompletedCheckoutAndTheDurableEventList) {
  Server s;
  Client c = s.client();
  Reply r = start(c, {{"lane", "lane-2"}, {"scene", {{"items", {item("05012345678900"), item("04006381333931")}}}}},
                  "complete-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  const std::string id = r.json()["id"];
  json co = wait_state(c, id, {"completed", "aborted", "needs_attention"});
  ASSERT_EQ(co["state"], "completed") << s.proc.log_text();
  EXPECT_EQ(co["items"].size(), 2u);
  // Paged event list: no gap, no duplicate, ends at last_seq.
  std::int64_t after = 0;
  while (true) {
    json page = c.get("/v1/checkouts/" + id + "/events?limit=7&after_seq=" + std::to_string(after), kReadToken).json();
    for (const auto& e : page["events"]) {
      EXPECT_EQ(e["seq"], after + 1);
      after = e["seq"];
    }
    if (!page["more"]) break;
  }
  EXPECT_EQ(after, co["last_seq"]);
  json totals = c.get("/v1/ledger/totals?by=day", kReadToken).json();
  ASSERT_EQ(totals["rows"].size(), 1u);
  EXPECT_EQ(totals["rows"][0]["total_cents"], 349 + 99);
}

TEST(Checkoutd, CancelMidRunKeepsTheItemsSoFar) {
  Server s;
  Client c = s.client();
  json items = json::array();
  for (int i = 0; i < 30; ++i) items.push_back(item("05012345678900"));
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", {{"delay_ms", 20}, {"items", items}}}}, "cancel-1");
  ASSERT_EQ(r.status, 202u);
  const std::string id = r.json()["id"];
  WsClient ws(s.proc.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
  while (auto m = ws.next(std::chrono::seconds(30))) {
    if ((*m)["type"] == "item.added") break;
  }
  Reply cancel = c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken);
  EXPECT_EQ(cancel.status, 202u);
  EXPECT_TRUE(cancel.json()["state"] == "canceling" || cancel.json()["state"] == "executing") << cancel.body;
  json co = wait_state(c, id, {"canceled", "aborted", "completed"});
  EXPECT_EQ(co["state"], "canceled");
  EXPECT_GE(co["items"].size(), 1u);
  EXPECT_LT(co["items"].size(), 30u);
  Reply again = c.request(bhttp::verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken);
  EXPECT_EQ(again.status, 409u);
  EXPECT_EQ(again.problem(), "checkout-final");
}

TEST(Checkoutd, IdempotentRetryAndBusyLane) {
  Server s;
  Client c = s.client();
  const json body = {{"lane", "lane-1"}, {"scene", {{"delay_ms", 50}, {"items", {item("05012345678900")}}}}};
  Reply first = start(c, body, "idem-1");
  ASSERT_EQ(first.status, 202u);
  Reply retry = start(c, body, "idem-1");
  EXPECT_EQ(retry.status, 202u);
  EXPECT_EQ(retry.json()["id"], first.json()["id"]);
  EXPECT_EQ(retry.header("Idempotent-Replayed"), "true");
  Reply other = start(c, {{"lane", "lane-1"}}, "idem-1");
  EXPECT_EQ(other.status, 422u);
  EXPECT_EQ(other.problem(), "idempotency-key-mismatch");
  Reply busy = start(c, {{"lane", "lane-1"}}, "idem-2");
  EXPECT_EQ(busy.status, 409u);
  EXPECT_EQ(busy.problem(), "lane-busy");
  Reply missing = c.request(bhttp::verb::post, "/v1/checkouts", kPosToken, body.dump());
  EXPECT_EQ(missing.status, 400u);
  EXPECT_EQ(missing.problem(), "missing-idempotency-key");
  EXPECT_EQ(start(c, {{"lane", "nowhere"}}, "idem-3").status, 404u);
}

TEST(Checkoutd, TokensAndRoles) {
  Server s;
  Client c = s.client();
  EXPECT_EQ(c.get("/v1/lanes").status, 401u);
  EXPECT_EQ(c.get("/v1/lanes", "not-a-real-token-at-all").status, 401u);
  EXPECT_EQ(c.get("/v1/lanes", kReadToken).status, 200u);
  Reply ro = start(c, {{"lane", "lane-1"}}, "auth-1", kReadToken);
  EXPECT_EQ(ro.status, 403u);
  EXPECT_EQ(ro.problem(), "forbidden");
  EXPECT_EQ(c.get("/v1/health").status, 200u);
  WsClient ws(s.proc.endpoint, "/v1/lanes/lane-1/stream");
  EXPECT_EQ(ws.handshake_status, 401u);
}

TEST(Checkoutd, PluginListSaysWhereEachPluginRuns) {
  Server s;
  Client c = s.client();
  // Lanes load their plugins on their own threads; a finished checkout means loaded.
  const Reply r = start(c, {{"lane", "lane-1"}}, "where-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  wait_state(c, r.json()["id"], {"completed", "aborted", "needs_attention"});
  // The defaults: driver and planner isolated, the reader in checkoutd.
  const json plugins = c.get("/v1/plugins", kReadToken).json()["plugins"];
  std::map<std::string, std::string> process;
  for (const json& p : plugins)
    if (p["loaded"] == true) process[p["kind"]] = p["process"];
  EXPECT_EQ(process["robot_driver"], "isolated") << plugins.dump();
  EXPECT_EQ(process["grasp_planner"], "isolated") << plugins.dump();
  EXPECT_EQ(process["barcode_reader"], "in_process") << plugins.dump();
}

TEST(Checkoutd, OversizeAndMalformedRequestsAreProblemsAndTheServerServes) {
  Server s;
  {
    Client c = s.client();
    Reply big = start(c, {{"lane", "lane-1"}, {"pad", std::string(20000, 'x')}}, "big-1");
    EXPECT_EQ(big.status, 413u);
    EXPECT_EQ(big.problem(), "body-too-large");
    EXPECT_EQ(big.header(bhttp::field::content_type), "application/problem+json");
  }
  {
    Client c = s.client();
    Reply r = c.request(bhttp::verb::get, "/v1/health", "", "", {{"X-Big", std::string(8000, 'h')}});
    EXPECT_EQ(r.status, 431u);
  }
  for (const char* raw : {"NOT HTTP AT ALL\r\n\r\n", "GET /v1/health HTTP/1.1\r\nContent-Length: -4\r\n\r\n",
                          "GET /%%% HTTP/1.1\r\nHost: x\r\n\r\n"}) {
    Client c = s.client();
    c.send_raw(raw);
    Reply r = c.read();
    EXPECT_EQ(r.status, 400u) << raw;
    EXPECT_EQ(r.problem(), "malformed-request") << raw;
  }
  Client c = s.client();
  EXPECT_EQ(start(c, json::array({1, 2}), "bad-1").status, 400u);
  EXPECT_EQ(c.request(bhttp::verb::post, "/v1/checkouts", kPosToken, "{oops", {{"Idempotency-Key", "bad-2"}}).status,
            400u);
  EXPECT_EQ(c.get("/v1/health").status, 200u);
}

TEST(Checkoutd, StreamReconnectWithAfterSeqHasNoGapNoDuplicate) {
  Server s;
  Client c = s.client();
  json items = json::array();
  for (int i = 0; i < 8; ++i) items.push_back(item("05012345678900"));
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", {{"delay_ms", 5}, {"items", items}}}}, "ws-1");
  ASSERT_EQ(r.status, 202u);
  const std::string id = r.json()["id"];
  std::vector<std::int64_t> seqs;
  bool done = false;
  int connections = 0;
  while (!done && connections < 200) {
    const std::string after = seqs.empty() ? "0" : std::to_string(seqs.back());
    WsClient ws(s.proc.endpoint, "/v1/checkouts/" + id + "/stream?after_seq=" + after, kReadToken);
    ASSERT_FALSE(ws.refused);
    ++connections;
    for (int n = 0; n < 5; ++n) {
      auto m = ws.next(std::chrono::seconds(30));
      if (!m) {
        done = true;
        break;
      }
      seqs.push_back((*m)["seq"]);
    }
    ws.drop();  // vanish without a close handshake, mid-stream
  }
  const json co = c.get("/v1/checkouts/" + id, kReadToken).json();
  EXPECT_EQ(co["state"], "completed");
  ASSERT_EQ(seqs.size(), static_cast<std::size_t>(co["last_seq"].get<std::int64_t>()));
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], static_cast<std::int64_t>(i + 1));
  EXPECT_GT(connections, 3);
}

TEST(Checkoutd, SigkillMidCheckoutThenRestartAbortsAndKeepsAcknowledgedItems) {
  TempDir dir;
  const json cfg = fake_config(dir.path);
  std::string id;
  std::vector<std::string> acknowledged;  // item.added events seen on the stream
  {
    CheckoutdProcess p(dir.path, cfg);
    Client c(p.endpoint);
    json items = json::array();
    for (int i = 0; i < 40; ++i) items.push_back(item("05012345678900"));
    Reply r = start(c, {{"lane", "lane-1"}, {"scene", {{"delay_ms", 10}, {"items", items}}}}, "crash-1");
    ASSERT_EQ(r.status, 202u);
    id = r.json()["id"];
    WsClient ws(p.endpoint, "/v1/checkouts/" + id + "/stream", kReadToken);
    while (auto m = ws.next(std::chrono::seconds(30))) {
      if ((*m)["type"] == "item.added") acknowledged.push_back(std::to_string((*m)["seq"].get<std::int64_t>()));
      if (acknowledged.size() == 3) break;
    }
    p.kill(SIGKILL);
  }
  ASSERT_EQ(acknowledged.size(), 3u);
  CheckoutdProcess again(dir.path, cfg);
  Client c(again.endpoint);
  const json co = c.get("/v1/checkouts/" + id, kReadToken).json();
  EXPECT_EQ(co["state"], "aborted");
  EXPECT_GE(co["items"].size(), acknowledged.size());
  for (const std::string& seq : acknowledged) {
    bool found = false;
    for (const auto& i : co["items"]) found |= std::to_string(i["event_seq"].get<std::int64_t>()) == seq;
    EXPECT_TRUE(found) << "item of event " << seq << " lost";
  }
  // The lane is free again and works.
  Reply r = start(c, {{"lane", "lane-1"}, {"scene", {{"items", {item("05012345678900")}}}}}, "crash-2");
  EXPECT_EQ(r.status, 202u) << r.body;
  EXPECT_EQ(wait_state(c, r.json()["id"], {"completed", "aborted"})["state"], "completed");
}

TEST(Checkoutd, SigtermStopsCleanlyWithStreamsOpen) {
  TempDir dir;
  CheckoutdProcess p(dir.path, fake_config(dir.path));
  Client c(p.endpoint);
  WsClient ws(p.endpoint, "/v1/lanes/lane-1/stream", kReadToken);
  ASSERT_FALSE(ws.refused);
  ASSERT_EQ(c.get("/v1/health").status, 200u);
  // The client keeps reading, as a real one would, so it answers the close.
  auto reader = std::async(std::launch::async, [&] { return ws.next(std::chrono::seconds(20)); });
  EXPECT_EQ(p.stop(), 0) << p.log_text();
  EXPECT_FALSE(reader.get());
  EXPECT_EQ(ws.close_code, 1001) << ws.error;
}

}  // namespace
}  // namespace checkout::integration
