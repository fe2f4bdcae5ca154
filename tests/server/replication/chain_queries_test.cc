// verify and totals against a real PostgreSQL.
#include "replication/chain_queries.h"

#include <gtest/gtest.h>

#include "server/replication/ledger_fill.h"
#include "server/replication/pg_fixture.h"

namespace checkout::replication {
namespace {

class ChainQueries : public testing::PgTest {
 protected:
  void ship_all(const std::string& store) {
    migrate_central(*db_);
    const int64_t cur = open_store(*db_, store);
    LedgerSource src(ledger_file_);
    const Batch b = src.read(cur, 100000);
    if (b.hi > b.lo) write_batch(*db_, store, b);
  }
};

TEST_F(ChainQueries, VerifyAgreesOnAFaithfulCopyAndCountsTheLagApart) {
  testing::fill_ledger(*ledger_, 8);
  ship_all("s1");
  testing::fill_ledger(*ledger_, 2);  // not shipped yet: lag, not a difference
  const auto rep = verify_store(*db_, "s1", ledger_file_);
  EXPECT_TRUE(rep.agree()) << rep.to_json().dump(1);
  EXPECT_GT(rep.local_gseq, rep.central_gseq);
  EXPECT_EQ(rep.local, rep.central);
  EXPECT_EQ(rep.local_hash.size(), 64u);
  EXPECT_EQ(rep.local_hash, rep.central_hash);
}

TEST_F(ChainQueries, VerifyFindsAnAlteredAndAMissingEvent) {
  testing::fill_ledger(*ledger_, 4);
  ship_all("s1");
  // Only an owner who disables the triggers can do this; verify must notice.
  db_->exec("ALTER TABLE events DISABLE TRIGGER USER");
  db_->exec(
      "UPDATE events SET payload = '{\"state\": \"forged\"}' WHERE store_id = 's1' AND gseq = 2");
  auto rep = verify_store(*db_, "s1", ledger_file_);
  EXPECT_FALSE(rep.agree());
  EXPECT_EQ(rep.local.events, rep.central.events);
  EXPECT_NE(rep.local_hash, rep.central_hash);
  db_->exec(
      "DELETE FROM events WHERE store_id = 's1' AND gseq = (SELECT max(gseq) FROM events WHERE "
      "store_id = 's1')");
  rep = verify_store(*db_, "s1", ledger_file_);
  ASSERT_FALSE(rep.agree());
  EXPECT_EQ(rep.local.events, rep.central.events + 1);
  EXPECT_NE(rep.problems.front().find("events"), std::string::npos) << rep.problems.front();
}

TEST_F(ChainQueries, VerifyNamesAStoreThatNeverShipped) {
  migrate_central(*db_);
  const auto rep = verify_store(*db_, "nobody-here", ledger_file_);
  ASSERT_FALSE(rep.agree());
  EXPECT_NE(rep.problems[0].find("never shipped"), std::string::npos);
}

TEST_F(ChainQueries, TotalsMatchTheStoresOwnTotals) {
  testing::fill_ledger(*ledger_, 9, "lane-1");
  testing::fill_ledger(*ledger_, 4, "lane-2");
  ship_all("s1");
  int64_t local_cents = 0, local_items = 0;
  for (const auto& t : ledger_->totals_by_day({})) {
    local_cents += t.total_cents;
    local_items += t.items;
  }
  const auto rows = totals_by_store_day(*db_, {std::string("s1"), std::nullopt, std::nullopt});
  ASSERT_FALSE(rows.empty());
  int64_t cents = 0, items = 0, checkouts = 0;
  for (const auto& r : rows) {
    EXPECT_EQ(r.store_id, "s1");
    EXPECT_EQ(r.currency, "EUR");
    cents += r.total_cents;
    items += r.items;
    checkouts += r.checkouts;
  }
  EXPECT_EQ(cents, local_cents);
  EXPECT_EQ(items, local_items);
  EXPECT_EQ(checkouts, 13);
  EXPECT_TRUE(
      totals_by_store_day(*db_, {std::string("other"), std::nullopt, std::nullopt}).empty());
  EXPECT_TRUE(totals_by_store_day(
                  *db_, {std::nullopt, std::string("2000-01-01"), std::string("2000-01-02")})
                  .empty());
}

}  // namespace
}  // namespace checkout::replication
