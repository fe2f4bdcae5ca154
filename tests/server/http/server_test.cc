// The HTTP server over loopback sockets: health, limits, malformed input,
// auth, fault injection, graceful stop.

#include <gtest/gtest.h>

#include "server/http/server_fixture.h"

namespace checkout::http::testing {
namespace {

using bhttp::verb;

TEST(HttpServer, HealthReportsBackendState) {
  ServerFixture f;
  Client c = f.client();
  Reply r = c.get("/v1/health");
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.header(bhttp::field::content_type), "application/json");
  const auto j = r.json();
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["version"], "0.1.0-test");
  EXPECT_EQ(j["ledger"]["ok"], true);
  EXPECT_EQ(j["plugins_loaded"], nlohmann::json::array({"fake_grasp", "fake_reader"}));

  f.backend->ledger_ok = false;
  r = c.get("/v1/health");  // same keep-alive connection
  EXPECT_EQ(r.status, 503u);
  EXPECT_EQ(r.json()["status"], "degraded");
  EXPECT_EQ(r.json()["ledger"]["message"], "disk I/O error");
}

TEST(HttpServer, UnknownPathIsProblem404AndServerKeepsServing) {
  ServerFixture f;
  Client c = f.client();
  Reply r = c.get("/v1/nothing-here");
  EXPECT_EQ(r.status, 404u);
  EXPECT_EQ(r.problem(), "not-found");
  EXPECT_EQ(r.json()["status"], 404);
  EXPECT_EQ(r.json()["instance"], "/v1/nothing-here");
  EXPECT_EQ(c.get("/v1/health").status, 200u);
}

TEST(HttpServer, WrongMethodIs405WithAllow) {
  ServerFixture f;
  Client c = f.client();
  Reply r = c.request(verb::delete_, "/v1/health");
  EXPECT_EQ(r.status, 405u);
  EXPECT_EQ(r.problem(), "method-not-allowed");
  EXPECT_EQ(r.header(bhttp::field::allow), "GET");
}

TEST(HttpServer, HeadOfHealthHasLengthButNoBody) {
  ServerFixture f;
  Client c = f.client();
  const Reply get = c.get("/v1/health");
  bhttp::request<bhttp::empty_body> req{verb::head, "/v1/health", 11};
  req.set(bhttp::field::host, "x");
  bhttp::write(c.stream(), req);
  bhttp::response_parser<bhttp::empty_body> p;
  p.skip(true);
  beast::flat_buffer buf;
  bhttp::read(c.stream(), buf, p);
  EXPECT_EQ(p.get().result_int(), 200u);
  EXPECT_EQ(p.get()[bhttp::field::content_length], std::to_string(get.body.size()));
}

TEST(HttpServer, OversizeBodyIs413ThenClosedAndServerServes) {
  ServerConfig cfg = test_config();
  cfg.limits.body_bytes = 1024;
  ServerFixture f(cfg);
  Client c = f.client();
  Reply r = c.request(verb::post, "/v1/checkouts", kPosToken, std::string(4096, 'x'),
                      {{"Idempotency-Key", "k1"}});
  EXPECT_EQ(r.status, 413u);
  EXPECT_EQ(r.problem(), "body-too-large");
  EXPECT_FALSE(r.keep_alive);
  EXPECT_TRUE(c.closed_by_server());
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
}

TEST(HttpServer, OversizeHeaderIs431) {
  ServerConfig cfg = test_config();
  cfg.limits.header_bytes = 1024;
  ServerFixture f(cfg);
  Client c = f.client();
  Reply r = c.request(verb::get, "/v1/health", "", "", {{"X-Padding", std::string(4000, 'a')}});
  EXPECT_EQ(r.status, 431u);
  EXPECT_EQ(r.problem(), "headers-too-large");
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
}

class MalformedRequest : public ::testing::TestWithParam<std::string> {};

TEST_P(MalformedRequest, Is400ProblemAndServerKeepsServing) {
  ServerFixture f;
  Client c = f.client();
  c.send_raw(GetParam());
  Reply r = c.read();
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.problem(), "malformed-request");
  EXPECT_EQ(r.header(bhttp::field::content_type), "application/problem+json");
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
}

INSTANTIATE_TEST_SUITE_P(
    Http, MalformedRequest,
    ::testing::Values("GARBAGE\r\n\r\n", "GET /v1/health HTTP/9.9\r\n\r\n",
                      "GET /v1/health HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n",
                      "GET /v1/health HTTP/1.1\r\nBad Header Name: x\r\n\r\n",
                      "POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nZZ\r\n",
                      "GET /v1/he%zzalth HTTP/1.1\r\nHost: x\r\n\r\n",
                      "GET v1/health HTTP/1.1\r\nHost: x\r\n\r\n"));

TEST(HttpServer, ClientVanishingAtEveryByteOfARequestLeavesServerServing) {
  ServerFixture f;
  const std::string request =
      "POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kPosToken +
      "\r\nIdempotency-Key: abc\r\nContent-Type: application/json\r\nContent-Length: 17\r\n\r\n{\"lane\":\"lane-1\"}";
  for (std::size_t n = 0; n < request.size(); n += 7) {
    Client c = f.client();
    c.send_raw(request.substr(0, n));
    c.shutdown();
  }
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
  EXPECT_EQ(f.client().get("/v1/lanes", kReadToken).json()["lanes"][0]["state"], "idle");
}

TEST(HttpServer, IdleConnectionIsClosedAfterTimeout) {
  ServerConfig cfg = test_config();
  cfg.limits.idle_timeout = std::chrono::milliseconds(200);
  ServerFixture f(cfg);
  Client c = f.client();
  c.send_raw("GET /v1/hea");  // a slow sender never finishing its request
  EXPECT_TRUE(c.closed_by_server());
}

TEST(HttpServer, ConnectionsOverTheLimitGet503) {
  ServerConfig cfg = test_config();
  cfg.limits.max_connections = 2;
  ServerFixture f(cfg);
  Client a = f.client();
  Client b = f.client();
  ASSERT_EQ(a.get("/v1/health").status, 200u);
  ASSERT_EQ(b.get("/v1/health").status, 200u);
  Client over = f.client();
  over.send_raw("GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  Reply r = over.read();
  EXPECT_EQ(r.status, 503u);
  EXPECT_EQ(r.problem(), "too-many-connections");
  a.shutdown();
  EXPECT_TRUE(a.closed_by_server());
  // A slot freed is a slot usable.
  for (int i = 0; i < 50 && f.server->open_connections() > 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(f.client().get("/v1/health").status, 200u);
}

TEST(HttpServer, BackendFailureOnEachCallIs500AndNextRequestWorks) {
  ServerFixture f;
  Client c = f.client();
  for (int n = 1; n <= 3; ++n) {
    f.backend->fail_call(n);
    int failures = 0;
    for (int i = 0; i < 3; ++i) {
      Reply r = c.get("/v1/lanes", kReadToken);
      if (r.status == 500u) {
        ++failures;
        EXPECT_EQ(r.problem(), "internal-error");
      } else {
        EXPECT_EQ(r.status, 200u);
      }
    }
    EXPECT_EQ(failures, 1) << "call " << n;
  }
}

TEST(HttpServer, PipelinedRequestsAnswerInOrder) {
  ServerFixture f;
  Client c = f.client();
  std::string batch;
  const char* paths[] = {"/v1/health", "/v1/nope", "/openapi.json", "/v1/health"};
  for (const char* p : paths) batch += std::string("GET ") + p + " HTTP/1.1\r\nHost: x\r\n\r\n";
  c.send_raw(batch);
  EXPECT_EQ(c.read().status, 200u);
  EXPECT_EQ(c.read().status, 404u);
  EXPECT_EQ(c.read().json()["openapi"], "3.1.0");
  EXPECT_EQ(c.read().status, 200u);
}

TEST(HttpServer, Http10RequestGetsAnswerThenClose) {
  ServerFixture f;
  Client c = f.client();
  c.send_raw("GET /v1/health HTTP/1.0\r\n\r\n");
  Reply r = c.read();
  EXPECT_EQ(r.status, 200u);
  EXPECT_TRUE(c.closed_by_server());
}

TEST(HttpServer, StopClosesIdleConnectionsAndRunReturns) {
  ServerFixture f;
  Client idle = f.client();
  ASSERT_EQ(idle.get("/v1/health").status, 200u);
  EXPECT_TRUE(f.stop());
  EXPECT_TRUE(idle.closed_by_server());
}

TEST(HttpServer, StopLetsAnInFlightRequestFinish) {
  auto backend = std::make_shared<FakeApiBackend>();
  backend->start_delay = std::chrono::milliseconds(300);
  ServerFixture f(test_config(), backend);
  Client c = f.client();
  bhttp::request<bhttp::string_body> req{verb::post, "/v1/checkouts", 11};
  req.set(bhttp::field::host, "x");
  req.set(bhttp::field::authorization, "Bearer " + kPosToken);
  req.set("Idempotency-Key", "k");
  req.set(bhttp::field::content_type, "application/json");
  req.body() = R"({"lane":"lane-1"})";
  req.prepare_payload();
  bhttp::write(c.stream(), req);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto stopped = std::async(std::launch::async, [&] { return f.stop(); });
  Reply r = c.read();
  EXPECT_EQ(r.status, 202u);
  EXPECT_FALSE(r.keep_alive);  // the answer says the connection ends
  EXPECT_TRUE(stopped.get());
}

TEST(HttpServer, ListenFailureNamesTheEndpoint) {
  ServerFixture f;
  asio::io_context ioc;
  ServerConfig cfg = test_config();
  cfg.endpoint = f.endpoint;  // taken
  Server second(ioc, cfg, f.backend);
  try {
    second.start();
    FAIL() << "start on a taken port succeeded";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(f.endpoint.port())), std::string::npos)
        << e.what();
  }
}

TEST(HttpServer, BadConfigIsRefusedNamingTheField) {
  asio::io_context ioc;
  ServerConfig cfg = test_config();
  cfg.limits.body_bytes = 0;
  EXPECT_THROW(
      {
        try {
          Server s(ioc, cfg, std::make_shared<FakeApiBackend>());
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("limits.body_bytes"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  cfg = test_config();
  cfg.tokens.push_back({"short", "abc", Role::pos});
  EXPECT_THROW(Server(ioc, cfg, std::make_shared<FakeApiBackend>()), std::invalid_argument);
}

TEST(HttpServer, MetricsCountRequestsByRoute) {
  ServerFixture f;
  Client c = f.client();
  c.get("/v1/health");
  c.get("/v1/health");
  c.get("/v1/checkouts/zzz", kReadToken);
  const std::string m = c.get("/metrics").body;
  EXPECT_NE(m.find("checkoutd_http_requests_total{method=\"GET\",route=\"/v1/health\",status=\"200\"} 2"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("route=\"/v1/checkouts/{id}\",status=\"404\"} 1"), std::string::npos) << m;
  EXPECT_NE(m.find("checkoutd_test_metric 1"), std::string::npos);
}

}  // namespace
}  // namespace checkout::http::testing
