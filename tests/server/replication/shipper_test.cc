// The shipping thread against a real PostgreSQL that goes away and comes back.
#include "replication/shipper.h"

#include <gtest/gtest.h>

#include <thread>

#include "replication/chain_queries.h"
#include "server/replication/ledger_fill.h"
#include "server/replication/pg_fixture.h"

namespace checkout::replication {
namespace {

using testing::PgTest;
using namespace std::chrono_literals;

Settings fast_settings(const std::string& store) {
  Settings s;
  s.store_id = store;
  s.batch_size = 7;  // many batches from few events
  s.poll = 20ms;
  s.retry_min = 20ms;
  s.retry_max = 200ms;
  s.lag_alert_events = 50;
  return s;
}

// Polls `pred` for up to 30 s.
template <class F>
bool eventually(F pred) {
  for (int i = 0; i < 1500; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return pred();
}

class ShipperTest : public PgTest {
 protected:
  int64_t central_events(const std::string& store) {
    PgConnection c(conninfo_, "test");
    return c.exec("SELECT count(*) FROM events WHERE store_id = $1", {store}).int64(0, 0);
  }
};

TEST_F(ShipperTest, ShipsEverythingInBatchesAndResumesFromTheCursor) {
  const int64_t first = testing::fill_ledger(*ledger_, 12);
  {
    Shipper s(fast_settings("s1"), conninfo_, ledger_file_);
    s.start();
    ASSERT_TRUE(eventually([&] { return s.status().central_gseq == first; }))
        << s.status().last_error;
    EXPECT_EQ(s.status().lag_events, 0);
    EXPECT_EQ(s.status().batches, (first + 6) / 7);
    EXPECT_EQ(s.status().events_shipped, first);
  }
  // A new process resumes where the cursor is; nothing is sent twice.
  const int64_t second = testing::fill_ledger(*ledger_, 5);
  Shipper s(fast_settings("s1"), conninfo_, ledger_file_);
  s.start();
  ASSERT_TRUE(eventually([&] { return s.status().central_gseq == first + second; }))
      << s.status().last_error;
  EXPECT_EQ(s.status().events_shipped, second);
  EXPECT_EQ(central_events("s1"), first + second);
  const auto rep = verify_store(*db_, "s1", ledger_file_);
  EXPECT_TRUE(rep.agree()) << rep.to_json().dump(1);
}

TEST_F(ShipperTest, KeepsGoingWhileTheDatabaseIsAwayAndCatchesUp) {
  Shipper s(fast_settings("s1"), conninfo_, ledger_file_);
  s.start();
  const int64_t a = testing::fill_ledger(*ledger_, 4);
  ASSERT_TRUE(eventually([&] { return s.status().central_gseq == a; })) << s.status().last_error;
  db_.reset();
  pg_->stop();
  // The store keeps writing; the shipper counts its failures and the lag grows.
  const int64_t b = testing::fill_ledger(*ledger_, 20);
  ASSERT_TRUE(eventually([&] { return s.status().errors >= 3 && s.status().lag_events == b; }));
  const auto down = s.status();
  EXPECT_FALSE(down.connected);
  EXPECT_FALSE(down.last_error.empty());
  EXPECT_EQ(down.last_error.find("dbname"), std::string::npos)
      << "the connection string leaked into a message";
  ASSERT_TRUE(s.degraded().has_value());
  EXPECT_EQ(s.degraded()->rfind("replication lag: ", 0), 0u) << *s.degraded();
  EXPECT_NE(
      s.metrics_text().find("checkoutd_replication_lag_events{store=\"s1\"} " + std::to_string(b)),
      std::string::npos)
      << s.metrics_text();
  pg_->start();
  ASSERT_TRUE(eventually([&] { return s.status().central_gseq == a + b; }))
      << s.status().last_error;
  EXPECT_TRUE(s.status().connected);
  EXPECT_FALSE(s.degraded().has_value());
  db_ = std::make_unique<PgConnection>(conninfo_, "test");
  EXPECT_EQ(central_events("s1"), a + b);
  EXPECT_TRUE(verify_store(*db_, "s1", ledger_file_).agree());
}

TEST_F(ShipperTest, TwoShippersWithOneStoreIdNeverDoubleAnEvent) {
  testing::fill_ledger(*ledger_, 30);
  Shipper x(fast_settings("same"), conninfo_, ledger_file_);
  Shipper y(fast_settings("same"), conninfo_, ledger_file_);
  x.start();
  y.start();
  const int64_t total = LedgerSource(ledger_file_).max_gseq();
  ASSERT_TRUE(eventually(
      [&] { return x.status().central_gseq == total && y.status().central_gseq == total; }));
  EXPECT_EQ(central_events("same"), total);
  EXPECT_EQ(x.status().events_shipped + y.status().events_shipped, total);
}

TEST_F(ShipperTest, RefusesToShipALedgerBehindItsCentralCopy) {
  testing::fill_ledger(*ledger_, 3);
  {
    Shipper s(fast_settings("s1"), conninfo_, ledger_file_);
    s.start();
    ASSERT_TRUE(
        eventually([&] { return s.status().lag_events == 0 && s.status().central_gseq > 0; }));
  }
  // A fresh, empty ledger claims to be the same store.
  const auto other = pg_->root() / "other.db";
  { ledger::Ledger fresh(other); }
  Shipper s(fast_settings("s1"), conninfo_, other);
  s.start();
  ASSERT_TRUE(eventually([&] { return s.status().errors > 0; }));
  EXPECT_NE(s.status().last_error.find("restored ledger"), std::string::npos)
      << s.status().last_error;
}

TEST(ParseIso, ReadsTheLedgersTimes) {
  const auto t = parse_iso_utc("1970-01-01T00:01:00.250Z");
  EXPECT_EQ(std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count(),
            60250);
  EXPECT_THROW(parse_iso_utc("yesterday"), std::invalid_argument);
}

}  // namespace
}  // namespace checkout::replication
