// API v1 over loopback against the in-memory backend: idempotency, auth,
// validation, resources, OpenAPI coverage, static files.

#include <atomic>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "server/http/server_fixture.h"

namespace checkout::http::testing {
namespace {

using bhttp::verb;
using nlohmann::json;

Reply start(Client& c, const std::string& key, const std::string& body = R"({"lane":"lane-1"})",
            const std::string& token = kPosToken) {
  std::map<std::string, std::string> h;
  if (!key.empty()) h["Idempotency-Key"] = key;
  return c.request(verb::post, "/v1/checkouts", token, body, h);
}

TEST(Api, StartReturns202WithLocationAndReplaysTheSameKey) {
  ServerFixture f;
  Client c = f.client();
  Reply r = start(c, "key-1");
  ASSERT_EQ(r.status, 202u) << r.body;
  const std::string id = r.json()["id"];
  EXPECT_EQ(r.header(bhttp::field::location), "/v1/checkouts/" + id);
  EXPECT_EQ(r.json()["state"], "accepted");
  EXPECT_EQ(r.json()["lane"], "lane-1");

  Reply again = start(c, "key-1");
  EXPECT_EQ(again.status, 202u);
  EXPECT_EQ(again.json()["id"], id);
  EXPECT_EQ(again.header("Idempotent-Replayed"), "true");

  Reply other = start(c, "key-1", R"({"lane":"lane-2"})");
  EXPECT_EQ(other.status, 422u);
  EXPECT_EQ(other.problem(), "idempotency-key-mismatch");
}

TEST(Api, StartNeedsAKeyAJsonObjectAndALane) {
  ServerFixture f;
  Client c = f.client();
  EXPECT_EQ(start(c, "").problem(), "missing-idempotency-key");
  EXPECT_EQ(start(c, "").status, 400u);
  EXPECT_EQ(start(c, "k", "{not json").problem(), "malformed-request");
  EXPECT_EQ(start(c, "k", "[1,2]").problem(), "invalid-request");
  EXPECT_EQ(start(c, "k", R"({"lane":7})").problem(), "invalid-request");
  Reply r = c.request(verb::post, "/v1/checkouts", kPosToken, "lane=lane-1",
                      {{"Idempotency-Key", "k"}, {"Content-Type", "application/x-www-form-urlencoded"}});
  EXPECT_EQ(r.status, 415u);
  EXPECT_EQ(start(c, "k", R"({"lane":"lane-9"})").status, 404u);
  EXPECT_EQ(c.get("/v1/health").status, 200u);
}

TEST(Api, SecondCheckoutOnABusyLaneIs409) {
  ServerFixture f;
  Client c = f.client();
  Reply first = start(c, "a");
  ASSERT_EQ(first.status, 202u);
  Reply busy = start(c, "b");
  EXPECT_EQ(busy.status, 409u);
  EXPECT_EQ(busy.problem(), "lane-busy");
  EXPECT_EQ(busy.json()["checkout_id"], first.json()["id"]);
  EXPECT_EQ(start(c, "c", R"({"lane":"lane-2"})").status, 202u);
}

TEST(Api, SameKeyWhileTheFirstIsInProgressIs409) {
  auto backend = std::make_shared<FakeApiBackend>();
  backend->start_delay = std::chrono::milliseconds(400);
  ServerConfig cfg = test_config();
  cfg.handler_threads = 3;
  ServerFixture f(cfg, backend);
  auto slow = std::async(std::launch::async, [&] {
    Client c = f.client();
    return start(c, "same").status;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  Client c = f.client();
  Reply second = start(c, "same");
  EXPECT_EQ(second.status, 409u);
  EXPECT_EQ(second.problem(), "idempotency-key-in-flight");
  EXPECT_EQ(slow.get(), 202u);
  EXPECT_EQ(start(c, "same").header("Idempotent-Replayed"), "true");
}

TEST(Api, TokensAndRoles) {
  ServerFixture f;
  Client c = f.client();
  Reply none = c.get("/v1/lanes");
  EXPECT_EQ(none.status, 401u);
  EXPECT_EQ(none.problem(), "unauthorized");
  EXPECT_EQ(none.header(bhttp::field::www_authenticate), "Bearer realm=\"checkoutd\"");
  EXPECT_EQ(c.get("/v1/lanes", "wrong-token-0123456789").status, 401u);
  EXPECT_EQ(c.request(verb::get, "/v1/lanes", "", "", {{"Authorization", "Basic abc"}}).status, 401u);
  EXPECT_EQ(c.get("/v1/lanes", kReadToken).status, 200u);
  Reply ro = start(c, "k", R"({"lane":"lane-1"})", kReadToken);
  EXPECT_EQ(ro.status, 403u);
  EXPECT_EQ(ro.problem(), "forbidden");
  EXPECT_EQ(start(c, "k", R"({"lane":"lane-1"})", kOperatorToken).status, 202u);
  EXPECT_EQ(c.get("/v1/health").status, 200u);     // open
  EXPECT_EQ(c.get("/openapi.json").status, 200u);  // open
}

TEST(Api, GetCancelAndEvents) {
  ServerFixture f;
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  f.backend->append(id, "checkout.state", {{"state", "executing"}});
  f.backend->append(id, "grasp.planned", {{"artifact", "grasp-0001.png"}});
  f.backend->append(id, "item.added", {{"gtin14", "05012345678900"}, {"name", "Tea"}, {"price_cents", 349}});

  Reply got = c.get("/v1/checkouts/" + id, kReadToken);
  ASSERT_EQ(got.status, 200u);
  EXPECT_EQ(got.json()["state"], "executing");
  EXPECT_EQ(got.json()["items"][0]["name"], "Tea");
  EXPECT_EQ(got.json()["totals"]["total_cents"], 349);
  EXPECT_EQ(c.get("/v1/checkouts/nope", kReadToken).status, 404u);

  Reply ev = c.get("/v1/checkouts/" + id + "/events?after_seq=1", kReadToken);
  ASSERT_EQ(ev.status, 200u);
  ASSERT_EQ(ev.json()["events"].size(), 2u);
  EXPECT_EQ(ev.json()["events"][0]["seq"], 2);
  EXPECT_EQ(ev.json()["events"][0]["artifact_url"], "/v1/checkouts/" + id + "/artifacts/grasp-0001.png");
  EXPECT_EQ(ev.json()["next_after_seq"], 3);
  EXPECT_EQ(c.get("/v1/checkouts/" + id + "/events?after_seq=-1", kReadToken).status, 400u);
  EXPECT_EQ(c.get("/v1/checkouts/" + id + "/events?limit=1", kReadToken).json()["more"], true);

  Reply cancel = c.request(verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken);
  EXPECT_EQ(cancel.status, 202u);
  EXPECT_EQ(cancel.json()["state"], "canceling");
  EXPECT_EQ(c.request(verb::post, "/v1/checkouts/" + id + ":cancel", kReadToken).status, 403u);
  f.backend->append(id, "checkout.state", {{"state", "canceled"}});
  Reply late = c.request(verb::post, "/v1/checkouts/" + id + ":cancel", kPosToken);
  EXPECT_EQ(late.status, 409u);
  EXPECT_EQ(late.problem(), "checkout-final");
  EXPECT_EQ(c.request(verb::post, "/v1/checkouts/zz:cancel", kPosToken).status, 404u);
}

TEST(Api, ACheckoutCarriesAnETagAndAnswers304WhileUnchanged) {
  ServerFixture f;
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  const std::string url = "/v1/checkouts/" + id;
  Reply first = c.get(url, kReadToken);
  ASSERT_EQ(first.status, 200u);
  const std::string tag = first.header(bhttp::field::etag);
  ASSERT_FALSE(tag.empty());
  EXPECT_EQ(tag.front(), '"') << "a strong tag is quoted: " << tag;
  EXPECT_EQ(first.header(bhttp::field::cache_control), "private, no-cache");

  Reply same = c.request(verb::get, url, kReadToken, "", {{"If-None-Match", tag}});
  EXPECT_EQ(same.status, 304u);
  EXPECT_TRUE(same.body.empty());
  EXPECT_EQ(same.header(bhttp::field::etag), tag);
  EXPECT_EQ(c.request(verb::get, url, kReadToken, "", {{"If-None-Match", "\"other\", " + tag}}).status, 304u);
  EXPECT_EQ(c.request(verb::get, url, kReadToken, "", {{"If-None-Match", "W/" + tag}}).status, 304u)
      << "If-None-Match compares weakly";
  EXPECT_EQ(c.request(verb::get, url, kReadToken, "", {{"If-None-Match", "*"}}).status, 304u);
  EXPECT_EQ(c.request(verb::get, url, kReadToken, "", {{"If-None-Match", "\"other\""}}).status, 200u);
  EXPECT_EQ(c.request(verb::get, url, kReadToken, "", {{"If-None-Match", "\"unterminated"}}).status, 200u);

  f.backend->append(id, "item.added", {{"gtin14", "05012345678900"}, {"name", "Tea"}, {"price_cents", 349}});
  Reply changed = c.request(verb::get, url, kReadToken, "", {{"If-None-Match", tag}});
  EXPECT_EQ(changed.status, 200u) << "a new event changes the checkout";
  EXPECT_NE(changed.header(bhttp::field::etag), tag);
  EXPECT_EQ(changed.json()["items"][0]["name"], "Tea");
  EXPECT_EQ(c.request(verb::get, url, "", "", {{"If-None-Match", tag}}).status, 401u)
      << "a tag is no way around the token";
}

// A backend that says when its data changed, as the real adapter does (the
// ledger's generation): GETs are then made once per version.
class VersionedFakeBackend : public FakeApiBackend {
 public:
  std::optional<std::uint64_t> data_version() override { return version.load(); }
  std::atomic<std::uint64_t> version{1};
};

TEST(Api, LedgerGetsAreMadeOncePerDataVersion) {
  auto backend = std::make_shared<VersionedFakeBackend>();
  ServerFixture f(test_config(), backend);
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  f.backend->append(id, "item.added", {{"gtin14", "05012345678900"}, {"name", "Tea"}, {"price_cents", 349}});
  const std::string items = "/v1/ledger/items?lane=lane-1&limit=10";

  Reply first = c.get(items, kReadToken);
  ASSERT_EQ(first.status, 200u);
  const int calls = backend->calls();
  Reply again = c.get(items, kReadToken);
  EXPECT_EQ(again.status, 200u);
  EXPECT_EQ(again.body, first.body);
  EXPECT_EQ(again.header(bhttp::field::etag), first.header(bhttp::field::etag));
  EXPECT_EQ(backend->calls(), calls) << "the same version: served without asking the backend";
  EXPECT_EQ(c.request(verb::get, items, kReadToken, "", {{"If-None-Match", first.header(bhttp::field::etag)}}).status,
            304u);

  c.get("/v1/ledger/items?lane=lane-1&limit=11", kReadToken);
  EXPECT_GT(backend->calls(), calls) << "another query is read afresh";

  backend->version = 2;
  const int before = backend->calls();
  EXPECT_EQ(c.get(items, kReadToken).status, 200u);
  EXPECT_GT(backend->calls(), before) << "a new version is read afresh";

  EXPECT_EQ(c.get("/v1/ledger/items?limit=0", kReadToken).status, 400u) << "bad filters are still refused";
  EXPECT_EQ(c.get("/v1/ledger/items?limit=0", kReadToken).status, 400u) << "and never cached";
  EXPECT_EQ(c.get(items, "").status, 401u) << "a cached body still needs a token";
  EXPECT_EQ(c.get("/v1/checkouts/nope", kReadToken).status, 404u);
}

TEST(Api, OnlyAnOperatorResumesAndOnlyAWaitingCheckout) {
  ServerFixture f;
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  const std::string resume = "/v1/checkouts/" + id + ":resume";
  Reply early = c.request(verb::post, resume, kOperatorToken);
  EXPECT_EQ(early.status, 409u);
  EXPECT_EQ(early.problem(), "checkout-not-waiting");
  f.backend->append(id, "checkout.state", {{"state", "needs_attention"}});
  EXPECT_EQ(c.request(verb::post, resume, kPosToken).status, 403u);
  EXPECT_EQ(c.request(verb::post, resume, kReadToken).status, 403u);
  Reply ok = c.request(verb::post, resume, kOperatorToken);
  EXPECT_EQ(ok.status, 202u);
  EXPECT_EQ(ok.json()["state"], "executing");
  EXPECT_EQ(c.request(verb::post, "/v1/checkouts/none:resume", kOperatorToken).status, 404u);
}

TEST(Api, ListsAndLedgerQueriesValidateFilters) {
  ServerFixture f;
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  f.backend->append(id, "item.added", {{"gtin14", "05012345678900"}, {"name", "Tea"}, {"price_cents", 349}});
  f.backend->append(id, "failure", {{"kind", "barcode_not_found"}, {"needs_person", true}});

  EXPECT_EQ(c.get("/v1/checkouts?lane=lane-1&state=accepted", kReadToken).json()["checkouts"].size(), 1u);
  EXPECT_EQ(c.get("/v1/checkouts?lane=lane-2", kReadToken).json()["checkouts"].size(), 0u);
  EXPECT_EQ(c.get("/v1/checkouts?state=flying", kReadToken).status, 400u);
  EXPECT_EQ(c.get("/v1/checkouts?since=yesterday", kReadToken).status, 400u);
  EXPECT_EQ(c.get("/v1/checkouts?since=2026-12-14T00:00:00Z", kReadToken).status, 200u);
  EXPECT_EQ(c.get("/v1/checkouts?limit=0", kReadToken).status, 400u);
  EXPECT_EQ(c.get("/v1/checkouts?limit=1001", kReadToken).status, 400u);

  Reply items = c.get("/v1/ledger/items?checkout_id=" + id, kReadToken);
  ASSERT_EQ(items.status, 200u);
  EXPECT_EQ(items.json()["items"][0]["gtin14"], "05012345678900");
  EXPECT_EQ(c.get("/v1/ledger/failures?needs_person=true", kReadToken).json()["failures"].size(), 1u);
  EXPECT_EQ(c.get("/v1/ledger/failures?needs_person=false", kReadToken).json()["failures"].size(), 0u);
  EXPECT_EQ(c.get("/v1/ledger/failures?needs_person=maybe", kReadToken).status, 400u);
  Reply totals = c.get("/v1/ledger/totals?by=day", kReadToken);
  EXPECT_EQ(totals.json()["rows"][0]["total_cents"], 349);
  EXPECT_EQ(c.get("/v1/ledger/totals?by=week", kReadToken).status, 400u);

  Reply receipt = c.get("/v1/checkouts/" + id + "/receipt", kReadToken);
  EXPECT_EQ(receipt.json()["lines"][0]["name"], "Tea");
  EXPECT_EQ(receipt.json()["total_cents"], 349);
  Reply text = c.get("/v1/checkouts/" + id + "/receipt?format=text", kReadToken);
  EXPECT_NE(text.body.find("1  Tea  3.49"), std::string::npos) << text.body;
  EXPECT_NE(text.body.find("total 3.49 EUR"), std::string::npos) << text.body;
}

TEST(Api, ArtifactsLanesPluginsAndStreamWithoutUpgrade) {
  ServerFixture f;
  Client c = f.client();
  const std::string id = start(c, "k").json()["id"];
  const std::string png("\x89PNG\r\n\x1a\n", 8);
  f.backend->add_artifact(id, "grasp-0001.png", png);
  Reply a = c.get("/v1/checkouts/" + id + "/artifacts/grasp-0001.png", kReadToken);
  EXPECT_EQ(a.status, 200u);
  EXPECT_EQ(a.header(bhttp::field::content_type), "image/png");
  EXPECT_EQ(a.body, png);
  EXPECT_EQ(c.get("/v1/checkouts/" + id, kReadToken).json()["artifacts"][0]["url"],
            "/v1/checkouts/" + id + "/artifacts/grasp-0001.png");
  EXPECT_EQ(c.get("/v1/checkouts/" + id + "/artifacts/none.png", kReadToken).status, 404u);

  Reply lanes = c.get("/v1/lanes", kReadToken);
  EXPECT_EQ(lanes.json()["lanes"][0]["state"], "busy");
  EXPECT_EQ(lanes.json()["lanes"][0]["current_checkout"], id);
  EXPECT_EQ(c.get("/v1/plugins", kReadToken).json()["plugins"][0]["kind"], "grasp_planner");
  EXPECT_EQ(c.get("/v1/plugins", kReadToken).json()["plugins"][0]["process"], "in_process");
  Reply s = c.get("/v1/checkouts/" + id + "/stream", kReadToken);
  EXPECT_EQ(s.status, 426u);
  EXPECT_EQ(s.problem(), "upgrade-required");
}

TEST(Api, UnwiredBackendPartIs503) {
  struct HealthOnly : FakeApiBackend {
    std::vector<Lane> lanes() override { return ApiBackend::lanes(); }
  };
  ServerFixture f(test_config(), std::make_shared<HealthOnly>());
  Client c = f.client();
  Reply r = c.get("/v1/lanes", kReadToken);
  EXPECT_EQ(r.status, 503u);
  EXPECT_EQ(r.problem(), "unavailable");
}

TEST(Api, OpenApiDescribesEveryRoute) {
  ServerFixture f;
  Client c = f.client();
  const json doc = c.get("/openapi.json").json();
  EXPECT_EQ(doc["openapi"], "3.1.0");
  const char* expected[][2] = {{"/v1/checkouts", "post"},
                               {"/v1/checkouts", "get"},
                               {"/v1/checkouts/{id}", "get"},
                               {"/v1/checkouts/{id}:cancel", "post"},
                               {"/v1/checkouts/{id}:resume", "post"},
                               {"/v1/checkouts/{id}/events", "get"},
                               {"/v1/checkouts/{id}/stream", "get"},
                               {"/v1/checkouts/{id}/receipt", "get"},
                               {"/v1/checkouts/{id}/artifacts/{name}", "get"},
                               {"/v1/lanes/{lane}/stream", "get"},
                               {"/v1/ledger/items", "get"},
                               {"/v1/ledger/failures", "get"},
                               {"/v1/ledger/totals", "get"},
                               {"/v1/lanes", "get"},
                               {"/v1/plugins", "get"},
                               {"/v1/health", "get"},
                               {"/metrics", "get"},
                               {"/openapi.json", "get"}};
  std::size_t ops = 0;
  for (const auto& [path, ops_at] : doc["paths"].items()) ops += ops_at.size();
  EXPECT_EQ(ops, std::size(expected));
  for (const auto& e : expected) {
    ASSERT_TRUE(doc["paths"].contains(e[0])) << e[0];
    EXPECT_TRUE(doc["paths"][e[0]].contains(e[1])) << e[0] << " " << e[1];
  }
  // Every $ref points at a schema that exists.
  const std::string text = doc.dump();
  for (std::size_t p = text.find("#/components/schemas/"); p != std::string::npos;
       p = text.find("#/components/schemas/", p + 1)) {
    const std::size_t start = p + std::string("#/components/schemas/").size();
    const std::string name = text.substr(start, text.find('"', start) - start);
    EXPECT_TRUE(doc["components"]["schemas"].contains(name)) << name;
  }
}

TEST(Api, ServesTheWebFolderAndNothingOutsideIt) {
  const auto root = std::filesystem::temp_directory_path() / ("http_web_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root / "sub");
  std::ofstream(root / "index.html") << "<h1>lane</h1>";
  std::ofstream(root / "sub" / "app.js") << "let x = 1;";
  std::ofstream(root.parent_path() / "secret.txt") << "nope";
  ServerConfig cfg = test_config();
  cfg.web_root = root;
  ServerFixture f(cfg);
  Client c = f.client();
  Reply index = c.get("/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.body, "<h1>lane</h1>");
  EXPECT_EQ(index.header(bhttp::field::content_type), "text/html; charset=utf-8");
  EXPECT_EQ(c.get("/sub/app.js").header(bhttp::field::content_type), "text/javascript; charset=utf-8");
  EXPECT_EQ(c.get("/../secret.txt").status, 404u);
  EXPECT_EQ(c.get("/sub/%2e%2e/%2e%2e/secret.txt").status, 404u);
  EXPECT_EQ(c.get("/missing.css").status, 404u);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace checkout::http::testing
