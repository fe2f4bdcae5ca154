#include "http/response_cache.h"

#include <gtest/gtest.h>

namespace checkout::http {
namespace {

TEST(ResponseCache, AnswersOnlyAtTheVersionItWasMadeAt) {
  ResponseCache cache(4);
  const auto put = cache.put("/v1/ledger/items?limit=5", 7, R"({"items":[]})");
  EXPECT_EQ(put->body, R"({"items":[]})");
  const auto got = cache.get("/v1/ledger/items?limit=5", 7);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->etag, put->etag);
  EXPECT_FALSE(cache.get("/v1/ledger/items?limit=5", 8)) << "the ledger moved on";
  EXPECT_FALSE(cache.get("/v1/ledger/items?limit=6", 7)) << "another query";
}

TEST(ResponseCache, ANewerBodyReplacesTheOlder) {
  ResponseCache cache(4);
  cache.put("/a", 1, "one");
  cache.put("/a", 2, "two");
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_FALSE(cache.get("/a", 1));
  ASSERT_TRUE(cache.get("/a", 2));
  EXPECT_EQ(cache.get("/a", 2)->body, "two");
}

TEST(ResponseCache, DropsTheLeastRecentlyUsed) {
  ResponseCache cache(2);
  cache.put("/a", 1, "a");
  cache.put("/b", 1, "b");
  ASSERT_TRUE(cache.get("/a", 1));
  cache.put("/c", 1, "c");
  EXPECT_TRUE(cache.get("/a", 1));
  EXPECT_FALSE(cache.get("/b", 1));
  EXPECT_TRUE(cache.get("/c", 1));
}

TEST(EntityTag, IsQuotedAndFollowsTheBytes) {
  const std::string a = entity_tag(R"({"state":"completed"})");
  EXPECT_EQ(a.size(), 18u);
  EXPECT_EQ(a.front(), '"');
  EXPECT_EQ(a.back(), '"');
  EXPECT_EQ(a, entity_tag(R"({"state":"completed"})"));
  EXPECT_NE(a, entity_tag(R"({"state":"completed "})"));
}

TEST(ResponseCache, RefusesAZeroCapacity) { EXPECT_THROW(ResponseCache(0), std::logic_error); }

}  // namespace
}  // namespace checkout::http
