// The statement cache of ledger::Connection: reused statements must behave as
// freshly compiled ones (bindings cleared, no snapshot kept), in every corner.
#include "ledger/sqlite.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/ledger/ledger_test_util.h"

namespace checkout::ledger {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

class SqliteCache : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = std::make_unique<Connection>(dir_ / "t.db", false);
    db_->exec("CREATE TABLE t (k INTEGER PRIMARY KEY, v TEXT)");
    for (int64_t k = 1; k <= 3; ++k) {
      const std::string v = "v" + std::to_string(k);
      db_->prepare("INSERT INTO t VALUES (?, ?)").bind(1, k).bind(2, std::string_view(v)).run();
    }
  }
  TempDir dir_;
  std::unique_ptr<Connection> db_;
};

TEST_F(SqliteCache, AReusedStatementStartsWithoutTheLastBindings) {
  {
    auto s = db_->prepare("SELECT v FROM t WHERE k = ?");
    s.bind(1, int64_t{2});
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.text(0), "v2");
  }
  auto again = db_->prepare("SELECT v FROM t WHERE k = ?");
  EXPECT_FALSE(again.step()) << "an unbound parameter is NULL: no row, not the last call's k = 2";
}

TEST_F(SqliteCache, TheSameTextInUseTwiceAtOnceGivesTwoStatements) {
  auto outer = db_->prepare("SELECT k FROM t ORDER BY k");
  ASSERT_TRUE(outer.step());
  EXPECT_EQ(outer.int64(0), 1);
  {
    auto inner = db_->prepare("SELECT k FROM t ORDER BY k");
    int n = 0;
    while (inner.step()) ++n;
    EXPECT_EQ(n, 3);
  }
  ASSERT_TRUE(outer.step());
  EXPECT_EQ(outer.int64(0), 2) << "the inner use must not have reset the outer one";
}

TEST_F(SqliteCache, AStatementLeftMidwayDoesNotKeepAnOldSnapshot) {
  Connection reader(dir_ / "t.db", true);
  {
    auto s = reader.prepare("SELECT count(*) FROM t");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.int64(0), 3);
  }
  db_->prepare("INSERT INTO t VALUES (?, ?)")
      .bind(1, int64_t{4})
      .bind(2, std::string_view("v4"))
      .run();
  auto s = reader.prepare("SELECT count(*) FROM t");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.int64(0), 4) << "the cached statement was reset, so it reads the new row";
}

TEST_F(SqliteCache, MoreTextsThanTheCacheHoldsStillRun) {
  for (std::size_t i = 0; i < 2 * Connection::kStatementCache; ++i) {
    auto s = db_->prepare("SELECT count(*) + " + std::to_string(i) + " FROM t");
    ASSERT_TRUE(s.step());
    EXPECT_EQ(s.int64(0), static_cast<int64_t>(3 + i));
  }
}

TEST_F(SqliteCache, BadSqlNamesTheProblemEveryTime) {
  for (int i = 0; i < 2; ++i) {
    try {
      db_->prepare("SELECT nope FROM t");
      FAIL() << "expected LedgerError";
    } catch (const LedgerError& e) {
      EXPECT_THAT(e.what(), HasSubstr("no such column: nope"));
    }
  }
}

TEST_F(SqliteCache, AFailedStepLeavesTheStatementUsable) {
  db_->exec("CREATE TABLE u (k INTEGER PRIMARY KEY)");
  db_->prepare("INSERT INTO u VALUES (?)").bind(1, int64_t{1}).run();
  EXPECT_THROW(db_->prepare("INSERT INTO u VALUES (?)").bind(1, int64_t{1}).run(), LedgerError);
  db_->prepare("INSERT INTO u VALUES (?)").bind(1, int64_t{2}).run();
  auto s = db_->prepare("SELECT count(*) FROM u");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.int64(0), 2);
}

}  // namespace
}  // namespace checkout::ledger
