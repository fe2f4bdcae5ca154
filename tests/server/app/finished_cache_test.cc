#include "app/finished_cache.h"

#include <gtest/gtest.h>

namespace checkout::app {
namespace {

http::Checkout checkout(const std::string& id, const std::string& state) {
  http::Checkout c;
  c.id = id;
  c.state = state;
  c.total_cents = 100;
  return c;
}

TEST(FinishedCache, KeepsFinishedCheckoutsOnly) {
  FinishedCache cache(8);
  cache.put(checkout("a", "completed"));
  cache.put(checkout("b", "executing"));
  cache.put(checkout("c", "needs_attention"));
  cache.put(checkout("d", "canceled"));
  cache.put(checkout("e", "aborted"));
  EXPECT_TRUE(cache.get("a"));
  EXPECT_FALSE(cache.get("b")) << "a running checkout changes";
  EXPECT_FALSE(cache.get("c")) << "needs_attention can be resumed";
  EXPECT_TRUE(cache.get("d"));
  EXPECT_TRUE(cache.get("e"));
  EXPECT_EQ(cache.get("a")->total_cents, 100);
}

TEST(FinishedCache, DropsTheLeastRecentlyUsedFirst) {
  FinishedCache cache(2);
  cache.put(checkout("a", "completed"));
  cache.put(checkout("b", "completed"));
  ASSERT_TRUE(cache.get("a"));  // b is now the least recently used
  cache.put(checkout("c", "completed"));
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_TRUE(cache.get("a"));
  EXPECT_FALSE(cache.get("b"));
  EXPECT_TRUE(cache.get("c"));
}

TEST(FinishedCache, RefusesAZeroCapacity) { EXPECT_THROW(FinishedCache(0), std::logic_error); }

}  // namespace
}  // namespace checkout::app
