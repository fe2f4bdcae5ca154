// The central schema and batch writing against a real PostgreSQL.
#include "replication/central.h"

#include <gtest/gtest.h>

#include "server/replication/ledger_fill.h"
#include "server/replication/pg_fixture.h"

namespace checkout::replication {
namespace {

using testing::PgTest;

class Central : public PgTest {};

TEST_F(Central, MigratesOnceAndAgainIsANoOp) {
  EXPECT_EQ(central_version(*db_), 0);
  const int v = migrate_central(*db_);
  EXPECT_EQ(v, central_migrations().back().version);
  EXPECT_EQ(migrate_central(*db_), v);
  EXPECT_EQ(count("SELECT count(*) FROM central_schema_migrations"),
            static_cast<int64_t>(central_migrations().size()));
}

TEST_F(Central, BatchWritesEveryTableAndMovesTheCursorOnlyFromWhereItIs) {
  migrate_central(*db_);
  const int64_t events = testing::fill_ledger(*ledger_, 10);
  EXPECT_EQ(open_store(*db_, "store-1"), 0);
  LedgerSource src(ledger_file_);
  const Batch b = src.read(0, 1000);
  EXPECT_EQ(b.events, events);
  write_batch(*db_, "store-1", b);
  EXPECT_EQ(open_store(*db_, "store-1"), events);
  EXPECT_EQ(count("SELECT count(*) FROM events"), events);
  EXPECT_EQ(count("SELECT count(*) FROM checkouts"), 10);
  // 10 checkouts with 1..4 items each (1+2+3+4+1+2+3+4+1+2 = 23), plus voids for i = 0, 5.
  EXPECT_EQ(count("SELECT count(*) FROM line_items"), 25);
  EXPECT_EQ(count("SELECT count(*) FROM line_items WHERE voids_line IS NOT NULL"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM failures"), 4);  // i = 0, 3, 6, 9
  // The same batch again is refused as a whole: the cursor moved past it.
  EXPECT_THROW(write_batch(*db_, "store-1", b), CursorMoved);
  EXPECT_EQ(count("SELECT count(*) FROM events"), events);
}

TEST_F(Central, TheKeyRefusesAnEventTwiceEvenPastTheCursorCheck) {
  migrate_central(*db_);
  testing::fill_ledger(*ledger_, 2);
  open_store(*db_, "s1");
  LedgerSource src(ledger_file_);
  Batch b = src.read(0, 3);
  write_batch(*db_, "s1", b);
  // A forged batch that claims to start at the cursor but repeats gseq 1..3.
  Batch again = src.read(0, 5);
  again.lo = b.hi;
  try {
    write_batch(*db_, "s1", again);
    FAIL() << "a doubled event was accepted";
  } catch (const PgError& e) {
    EXPECT_EQ(e.sqlstate(), "23505") << e.what();  // unique_violation
  }
  EXPECT_EQ(count("SELECT count(*) FROM events"), 3);
  EXPECT_EQ(open_store(*db_, "s1"), 3);
}

TEST_F(Central, IsAppendOnlyAndTheCursorOnlyMovesForward) {
  migrate_central(*db_);
  testing::fill_ledger(*ledger_, 3);
  open_store(*db_, "s1");
  LedgerSource src(ledger_file_);
  write_batch(*db_, "s1", src.read(0, 1000));
  for (const char* sql :
       {"UPDATE events SET type = 'x'", "DELETE FROM events", "TRUNCATE events CASCADE",
        "UPDATE line_items SET price_cents = 0", "DELETE FROM failures", "DELETE FROM checkouts",
        "UPDATE store_cursors SET last_gseq = 1", "DELETE FROM store_cursors"}) {
    try {
      db_->exec(sql);
      ADD_FAILURE() << "accepted: " << sql;
    } catch (const PgError& e) {
      EXPECT_TRUE(e.refused()) << e.what();
      const std::string what = e.what();
      EXPECT_TRUE(what.find("append-only") != std::string::npos ||
                  what.find("only move forward") != std::string::npos)
          << sql << ": " << what;
    }
  }
  // The store role may insert and read, not update or delete.
  db_->exec("CREATE ROLE store_7 LOGIN IN ROLE checkout_store");
  PgConnection store(conninfo_ + " user=store_7", "test");
  EXPECT_EQ(store.exec("SELECT count(*) FROM events").int64(0, 0),
            count("SELECT count(*) FROM events"));
  EXPECT_THROW(store.exec("DELETE FROM events"), PgError);
  EXPECT_THROW(store.exec("ALTER TABLE events DISABLE TRIGGER ALL"), PgError);
}

TEST_F(Central, ViewsAnswerHeadOfficesQuestions) {
  migrate_central(*db_);
  testing::fill_ledger(*ledger_, 10, "lane-1");
  testing::fill_ledger(*ledger_, 5, "lane-2");
  open_store(*db_, "s1");
  LedgerSource src(ledger_file_);
  write_batch(*db_, "s1", src.read(0, 100000));
  // Prices: 100, 110, 120, unpriced; a void subtracts 100.
  // lane-1: i%4 = 0..3 over i<10 -> item counts 1,2,3,4,1,2,3,4,1,2; lane-2: 1,2,3,4,1.
  auto money = [](int items) {
    int s = 0;
    for (int k = 0; k < items && k < 3; ++k) s += 100 + 10 * k;
    return s;
  };
  int64_t expect = 0;
  for (int i = 0; i < 10; ++i) expect += money(i % 4 + 1) - (i % 5 == 0 ? 100 : 0);
  for (int i = 0; i < 5; ++i) expect += money(i % 4 + 1) - (i % 5 == 0 ? 100 : 0);
  EXPECT_EQ(count("SELECT sum(total_cents) FROM sales_by_store_day WHERE store_id = 's1'"), expect);
  EXPECT_EQ(count("SELECT sum(checkouts) FROM sales_by_store_day"), 15);
  // Ledger's own totals agree.
  int64_t local = 0;
  for (const auto& t : ledger_->totals_by_day({})) local += t.total_cents;
  EXPECT_EQ(local, expect);
  EXPECT_EQ(count("SELECT sold FROM items_per_gtin WHERE gtin14 = '05012345678900'"), 15);
  EXPECT_EQ(count("SELECT voided FROM items_per_gtin WHERE gtin14 = '05012345678900'"),
            3);  // i = 0, 5 and lane-2 i = 0
  EXPECT_EQ(count("SELECT failures FROM failure_classes_per_lane WHERE lane = 'lane-1' AND kind = "
                  "'slipped'"),
            4);
  EXPECT_EQ(count("SELECT failures FROM failure_classes_per_lane WHERE lane = 'lane-2' AND kind = "
                  "'slipped'"),
            2);
  EXPECT_EQ(count("SELECT count(*) FROM needs_attention_resolution WHERE resolved_to = 'running' "
                  "AND time_to_resolution >= interval '0'"),
            3);
  EXPECT_EQ(count("SELECT count(*) FROM needs_attention_resolution WHERE resolved_at IS NULL"), 0);
}

}  // namespace
}  // namespace checkout::replication
