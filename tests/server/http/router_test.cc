#include <gtest/gtest.h>

#include "http/router.h"

namespace checkout::http {
namespace {

using beast_http::verb;

Handler noop() {
  return [](RequestContext&) { return Response{}; };
}

TEST(Router, MatchesLiteralParamAndSuffixSegments) {
  Router r;
  r.add(verb::get, "/v1/checkouts/{id}", Access::read, noop());
  r.add(verb::post, "/v1/checkouts/{id}:cancel", Access::write, noop());
  r.add(verb::get, "/v1/checkouts/{id}/artifacts/{name}", Access::read, noop());

  auto m = r.match(verb::get, "/v1/checkouts/abc");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.params.at("id"), "abc");

  m = r.match(verb::post, "/v1/checkouts/abc:cancel");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.route->pattern, "/v1/checkouts/{id}:cancel");
  EXPECT_EQ(m.params.at("id"), "abc");

  m = r.match(verb::get, "/v1/checkouts/abc:cancel");  // ':' never inside an id
  EXPECT_EQ(m.route, nullptr);
  EXPECT_EQ(m.allowed, std::vector<verb>{verb::post});

  m = r.match(verb::get, "/v1/checkouts/a/artifacts/grasp-1.png");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.params.at("name"), "grasp-1.png");

  EXPECT_EQ(r.match(verb::get, "/v1/checkouts").route, nullptr);
  EXPECT_EQ(r.match(verb::get, "/v1/checkouts/").route, nullptr);
  EXPECT_TRUE(r.match(verb::get, "/v1/checkouts/").allowed.empty());
}

TEST(Router, RefusesBadAndDuplicatePatterns) {
  Router r;
  r.add(verb::get, "/a/{id}", Access::read, noop());
  EXPECT_THROW(r.add(verb::get, "/a/{id}", Access::read, noop()), std::invalid_argument);
  EXPECT_THROW(r.add(verb::get, "a", Access::read, noop()), std::invalid_argument);
  EXPECT_THROW(r.add(verb::get, "/a/{}", Access::read, noop()), std::invalid_argument);
  EXPECT_THROW(r.add(verb::get, "/a/x{y", Access::read, noop()), std::invalid_argument);
}

TEST(Target, DecodesPathAndQuery) {
  const Target t = parse_target("/v1/ledger/items?lane=lane%201&since=2026-12-14&flag&x=a+b");
  EXPECT_EQ(t.path, "/v1/ledger/items");
  EXPECT_EQ(t.query.at("lane"), "lane 1");
  EXPECT_EQ(t.query.at("since"), "2026-12-14");
  EXPECT_EQ(t.query.at("flag"), "");
  EXPECT_EQ(t.query.at("x"), "a b");
  EXPECT_EQ(parse_target("/v1/checkouts/a%3Ab").path, "/v1/checkouts/a:b");
}

TEST(Target, RefusesBadEscapesEncodedSlashAndNul) {
  EXPECT_THROW(parse_target("/a%zz"), ProblemError);
  EXPECT_THROW(parse_target("/a%2"), ProblemError);
  EXPECT_THROW(parse_target("/a%2Fb"), ProblemError);
  EXPECT_THROW(parse_target("/a%00"), ProblemError);
  EXPECT_THROW(parse_target("http://x/a"), ProblemError);
  EXPECT_THROW(parse_target(""), ProblemError);
}

}  // namespace
}  // namespace checkout::http
