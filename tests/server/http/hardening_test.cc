// Regression tests for the HTTP findings of the attack run (issue 13): each one
// reproduces an attack that worked before the fix.

#include <sys/socket.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/http/server_fixture.h"

namespace checkout::http::testing {
namespace {

using bhttp::verb;

// Peak resident memory of this process (server and client share it), in MB.
double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

// Sends `prefix`, then `mb` MB of `fill` without any line end; stops at the first
// failed send (the server closed). Returns the MB actually sent.
double flood(tcp::endpoint ep, const std::string& prefix, char fill, int mb) {
  asio::io_context ioc;
  tcp::socket s(ioc);
  s.connect(ep);
  set_socket_timeout(s, std::chrono::seconds(5));
  ::send(s.native_handle(), prefix.data(), prefix.size(), MSG_NOSIGNAL);
  const std::string block(1 << 20, fill);
  int sent = 0;
  for (; sent < mb; ++sent) {
    std::size_t off = 0;
    while (off < block.size()) {
      const ssize_t n =
          ::send(s.native_handle(), block.data() + off, block.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return sent + off / double(block.size());
      off += static_cast<std::size_t>(n);
    }
  }
  return sent;
}

void expect_bounded_flood(const std::string& what, const std::string& prefix) {
  ServerFixture f;
  const double before = peak_rss_mb();
  const double sent = flood(f.endpoint, prefix, 'a', 64);
  const double after = peak_rss_mb();
  std::printf("%s: sent %.1f MB, peak RSS %.1f MB -> %.1f MB\n", what.c_str(), sent, before, after);
  ::testing::Test::RecordProperty("peak_rss_growth_mb", std::to_string(after - before));
  // Before the fix the read buffer held the whole flood (64 MB and more).
  EXPECT_LT(after - before, 24.0) << what;
  EXPECT_EQ(f.client().get("/v1/health").status, 200u) << "the server still serves";
}

// Finding 1: a chunk extension without a line end grew the session's buffer
// without bound (62 MB -> 1.1 GB in 2 s).
TEST(HttpHardening, ChunkExtensionFloodKeepsMemoryBounded) {
  expect_bounded_flood(
      "chunk extension",
      "POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n1;ext=");
}

// Finding 1: so did a trailer section that never ends.
TEST(HttpHardening, TrailerFloodKeepsMemoryBounded) {
  expect_bounded_flood(
      "trailer",
      "POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
      "1\r\na\r\n0\r\nX-Trailer: ");
}

// Finding 1: a refused chunk header is a 431 problem, not a silent close.
TEST(HttpHardening, OversizeChunkHeaderIs431) {
  ServerFixture f;
  Client c = f.client();
  c.send_raw("POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n1;ext=" +
             std::string(64 * 1024, 'a') + "\r\na\r\n0\r\n\r\n");
  const Reply r = c.read();
  EXPECT_EQ(r.status, 431u);
  EXPECT_EQ(r.problem(), "headers-too-large");
}

// Finding 6: every invented method became a label of /metrics (82 MB for 20,000).
TEST(HttpHardening, InventedMethodsDoNotGrowMetrics) {
  ServerFixture f;
  Client c = f.client();
  for (int i = 0; i < 2000; ++i) {
    c.send_raw("XMETHOD" + std::to_string(i) + " /v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
    const Reply r = c.read();
    ASSERT_GE(r.status, 400u);
  }
  const Reply m = f.client().get("/metrics");
  ASSERT_EQ(m.status, 200u);
  EXPECT_EQ(m.body.find("XMETHOD"), std::string::npos);
  EXPECT_NE(m.body.find("method=\"other\""), std::string::npos);
  EXPECT_LT(m.body.size(), 64u * 1024) << "metrics stay small";
}

// Finding 7: one client's idle sockets took every connection slot.
TEST(HttpHardening, OneClientsIdleSocketsLeaveRoomForOthers) {
  ServerConfig cfg = test_config();
  cfg.limits.max_connections = 16;
  cfg.limits.max_connections_per_client = 8;
  ServerFixture f(cfg);
  asio::io_context ioc;
  std::vector<std::unique_ptr<tcp::socket>> idle;
  for (int i = 0; i < 20; ++i) {
    idle.push_back(std::make_unique<tcp::socket>(ioc));
    idle.back()->connect(f.endpoint);
    set_socket_timeout(*idle.back(), std::chrono::seconds(5));
  }
  // The last one is over this client's share: it is told so.
  {
    beast::flat_buffer b;
    bhttp::response<bhttp::string_body> res;
    bhttp::read(*idle.back(), b, res);
    EXPECT_EQ(res.result_int(), 503u);
    EXPECT_NE(res.body().find("too many connections from 127.0.0.1"), std::string::npos)
        << res.body();
  }
  // Another client (another loopback address) still gets in.
  tcp::socket other(ioc);
  other.open(tcp::v4());
  other.bind({asio::ip::make_address("127.0.0.2"), 0});
  other.connect(f.endpoint);
  set_socket_timeout(other, std::chrono::seconds(5));
  bhttp::request<bhttp::empty_body> req{verb::get, "/v1/health", 11};
  req.set(bhttp::field::host, "x");
  bhttp::write(other, req);
  beast::flat_buffer b;
  bhttp::response<bhttp::string_body> res;
  bhttp::read(other, b, res);
  EXPECT_EQ(res.result_int(), 200u) << res.body();
}

// Finding 13: a Transfer-Encoding other than chunked was ignored and the body
// parsed as the next request (request smuggling).
TEST(HttpHardening, NonChunkedTransferEncodingIs400AndCloses) {
  ServerFixture f;
  Client c = f.client();
  c.send_raw(
      "POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n"
      "Content-Type: application/json\r\n\r\nGET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  const Reply r = c.read();
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.problem(), "malformed-request");
  EXPECT_TRUE(c.closed_by_server()) << "the smuggled request must not be answered";
}

// Finding 10: a 100,000-deep body crashed the server with body_bytes raised, and
// was a 500 at the default.
TEST(HttpHardening, DeeplyNestedBodyIs400) {
  ServerConfig cfg = test_config();
  cfg.limits.body_bytes = 1 << 20;
  ServerFixture f(cfg);
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const Reply r =
      f.client().request(verb::post, "/v1/checkouts", kPosToken,
                         R"({"lane":"lane-1","x":)" + deep + "}", {{"Idempotency-Key", "deep-1"}});
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.problem(), "malformed-request");
  EXPECT_NE(r.json()["detail"].get<std::string>().find("deeper than 32"), std::string::npos);
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
}

// Finding 5: health answered 200 "ok" while the backend could not do its job.
TEST(HttpHardening, HealthIs503WhenTheBackendReportsAProblem) {
  ServerFixture f;
  f.backend->health_problems = {"every lane is out of service"};
  const Reply r = f.client().get("/v1/health");
  EXPECT_EQ(r.status, 503u);
  EXPECT_EQ(r.json()["status"], "degraded");
  EXPECT_EQ(r.json()["problems"], nlohmann::json::array({"every lane is out of service"}));
}

// Finding 15: since with a UTC offset was compared as text; impossible dates passed.
TEST(HttpHardening, TimeFiltersAreValidatedAndNormalisedToUtc) {
  ServerFixture f;
  Client c = f.client();
  for (const char* bad : {"2026-13-99", "2026-02-29", "2026-04-31", "2026-12-14T24:00:00Z",
                          "2026-12-14T10:00:00+25:00"}) {
    const Reply r = c.get(std::string("/v1/ledger/items?since=") + bad, kReadToken);
    EXPECT_EQ(r.status, 400u) << bad;
  }
  ASSERT_EQ(c.get("/v1/ledger/items?since=2026-12-14T03:00:00%2B02:00&until=2026-12-14", kReadToken)
                .status,
            200u);
  ASSERT_TRUE(f.backend->last_filter);
  EXPECT_EQ(f.backend->last_filter->since, "2026-12-14T01:00:00.000Z");
  EXPECT_EQ(f.backend->last_filter->until, "2026-12-14T00:00:00.000Z");
  ASSERT_EQ(c.get("/v1/ledger/items?since=2028-02-29T00:30:00.5-01:00", kReadToken).status, 200u);
  EXPECT_EQ(f.backend->last_filter->since, "2028-02-29T01:30:00.500Z");
}

// Finding 16: a lane stream replayed a checkout of another lane.
TEST(HttpHardening, LaneStreamRefusesAnotherLanesCheckout) {
  ServerFixture f;
  const Reply started =
      f.client().request(verb::post, "/v1/checkouts", kPosToken, R"({"lane":"lane-2"})",
                         {{"Idempotency-Key", "other-lane"}});
  ASSERT_EQ(started.status, 202u);
  const std::string id = started.json()["id"];
  WsClient ws(f.endpoint, "/v1/lanes/lane-1/stream?checkout_id=" + id, kReadToken);
  EXPECT_TRUE(ws.refused);
  EXPECT_EQ(ws.handshake_status, 404u);
  WsClient own(f.endpoint, "/v1/lanes/lane-2/stream?checkout_id=" + id, kReadToken);
  EXPECT_FALSE(own.refused);
}

}  // namespace
}  // namespace checkout::http::testing
