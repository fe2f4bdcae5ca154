#include "ledger/ledger.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "ledger/migrations.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::ledger {
namespace {

using ::testing::HasSubstr;
using testing::item;
using testing::TempDir;

TEST(Ledger, CreatesAndMigratesAnEmptyFile) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  EXPECT_EQ(l.schema_version(), builtin_migrations().back().version);
  EXPECT_TRUE(l.healthy());
  Connection c(dir / "ledger.db", true);
  auto s = c.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.text(0), "wal");
}

TEST(Ledger, ReopeningAnExistingLedgerKeepsItsRows) {
  TempDir dir;
  std::string id;
  {
    Ledger l(dir / "ledger.db");
    id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
    l.append_line_item(id, item("05012345678900", 499));
  }
  Ledger again(dir / "ledger.db");
  auto c = again.checkout(id);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->item_count, 1);
  EXPECT_EQ(c->total_cents, 499);
  EXPECT_EQ(c->state, "accepted");
}

TEST(Ledger, AppliesANewMigrationToAnExistingLedger) {
  TempDir dir;
  { Ledger l(dir / "ledger.db"); }
  std::vector<Migration> ms = builtin_migrations();
  const int next = ms.back().version + 1;
  ms.push_back({next, "test_add_table.sql", "CREATE TABLE extra (x INTEGER) STRICT;"});
  Connection c(dir / "ledger.db", false);
  EXPECT_EQ(migrate(c, ms), next);
  c.exec("INSERT INTO extra VALUES (1)");
  EXPECT_EQ(migrate(c, ms), next);  // idempotent
}

TEST(Ledger, AFailedMigrationIsRolledBackWhole) {
  TempDir dir;
  { Ledger l(dir / "ledger.db"); }
  std::vector<Migration> ms = builtin_migrations();
  const int before = ms.back().version;
  ms.push_back({before + 1, "test_broken.sql", "CREATE TABLE half (x INTEGER) STRICT; THIS IS NOT SQL;"});
  Connection c(dir / "ledger.db", false);
  try {
    migrate(c, ms);
    FAIL() << "broken migration accepted";
  } catch (const LedgerError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test_broken.sql"));
  }
  auto s = c.prepare("SELECT count(*) FROM sqlite_master WHERE name = 'half'");
  s.step();
  EXPECT_EQ(s.int64(0), 0);
  auto v = c.prepare("PRAGMA user_version");
  v.step();
  EXPECT_EQ(v.int64(0), before);
}

TEST(Ledger, RefusesALedgerFromANewerVersion) {
  TempDir dir;
  { Ledger l(dir / "ledger.db"); }
  {
    Connection c(dir / "ledger.db", false);
    c.exec("PRAGMA user_version = 999");
  }
  try {
    Ledger l(dir / "ledger.db");
    FAIL() << "newer ledger opened";
  } catch (const LedgerError& e) {
    EXPECT_THAT(e.what(), HasSubstr("schema version 999"));
    EXPECT_THAT(e.what(), HasSubstr("newer"));
  }
}

TEST(Ledger, RefusesAFileThatIsNotADatabase) {
  TempDir dir;
  std::ofstream(dir / "junk.db") << "this is definitely not an sqlite file, it is long enough to be read";
  try {
    Ledger l(dir / "junk.db");
    FAIL() << "junk opened";
  } catch (const LedgerError& e) {
    EXPECT_THAT(e.what(), HasSubstr("junk.db"));
  }
}

class AppendOnly : public ::testing::TestWithParam<std::string> {};

TEST_P(AppendOnly, RefusesUpdateDeleteAndReplace) {
  TempDir dir;
  std::string id;
  {
    Ledger l(dir / "ledger.db");
    id = l.create_checkout("lane-1", {{"x", 1}}, "EUR", std::string("key-1"), "hash");
    l.append_line_item(id, item("05012345678900", 499));
    l.append_failure(id, "missed", "closed on nothing", false);
  }
  Connection c(dir / "ledger.db", false);
  const std::string table = GetParam();
  auto count = [&] {
    auto s = c.prepare("SELECT count(*) FROM " + table);
    s.step();
    return s.int64(0);
  };
  const int64_t before = count();
  ASSERT_GT(before, 0);
  EXPECT_THROW(c.exec("UPDATE " + table + " SET rowid = rowid"), LedgerError);
  EXPECT_THROW(c.exec("DELETE FROM " + table), LedgerError);
  // Copy the first row onto itself: REPLACE must hit the DELETE trigger.
  try {
    c.exec("INSERT OR REPLACE INTO " + table + " SELECT * FROM " + table + " LIMIT 1");
    FAIL() << "INSERT OR REPLACE accepted on " << table;
  } catch (const LedgerError& e) {
    EXPECT_THAT(e.what(), HasSubstr("append-only"));
  }
  EXPECT_EQ(count(), before);
}

INSTANTIATE_TEST_SUITE_P(Tables, AppendOnly,
                         ::testing::Values("checkouts", "events", "line_items", "failures", "idempotency_keys"));

TEST(Ledger, StrictTablesRejectTextMoney) {
  TempDir dir;
  std::string id;
  {
    Ledger l(dir / "ledger.db");
    id = l.create_checkout("lane-1", {{"x", 1}}, "EUR", std::nullopt, "");
  }
  Connection c(dir / "ledger.db", false);
  EXPECT_THROW(c.exec("INSERT INTO products VALUES ('05012345678900', 'x', '4.99', 'EUR')"), LedgerError);
}

TEST(Ledger, EventsAreNumberedPerCheckoutAndLaneWide) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto a = l.create_checkout("lane-1", {{"n", 1}}, "EUR", std::nullopt, "");
  const auto b = l.create_checkout("lane-1", {{"n", 2}}, "EUR", std::nullopt, "");
  l.append_event(a, "capture", {{"ok", true}});
  l.append_event(b, "capture", {{"ok", true}});
  const auto e = l.append_event(a, "plan", {{"grasps", 3}});
  EXPECT_EQ(e.seq, 3);
  auto ev = l.events(a, 1);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].seq, 2);
  EXPECT_EQ(ev[1].type, "plan");
  EXPECT_EQ(ev[1].payload["grasps"], 3);
  auto lane = l.lane_events("lane-1", 0);
  ASSERT_EQ(lane.size(), 5u);
  for (size_t i = 1; i < lane.size(); ++i) EXPECT_GT(lane[i].gseq, lane[i - 1].gseq);
  EXPECT_THROW(l.append_event("co_nope", "x", nlohmann::json::object()), LedgerError);
}

TEST(Ledger, TotalsCountVoidsAndUnpricedItems) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"n", 1}}, "EUR", std::nullopt, "");
  l.append_line_item(id, item("05012345678900", 499));
  l.append_line_item(id, item("00012345678905", 250));
  l.append_line_item(id, item("04006381333931", std::nullopt));
  auto v = item("00012345678905", 250);
  v.voids_line = 2;
  l.append_line_item(id, v);
  auto c = l.checkout(id);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->item_count, 2);
  EXPECT_EQ(c->total_cents, 499);
  EXPECT_EQ(c->unpriced_items, 1);
  auto days = l.totals_by_day({});
  ASSERT_EQ(days.size(), 1u);
  EXPECT_EQ(days[0].items, 2);
  EXPECT_EQ(days[0].total_cents, 499);
  EXPECT_THROW(l.append_line_item(id, item("123", 1)), LedgerError);
}

TEST(Ledger, StateDerivesFromTheLatestStateEvent) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"n", 1}}, "EUR", std::nullopt, "");
  l.append_event(id, "checkout.state", {{"state", "executing"}});
  EXPECT_EQ(l.unfinished_checkouts().size(), 1u);
  l.append_event(id, "checkout.state", {{"state", "completed"}});
  EXPECT_EQ(l.checkout(id)->state, "completed");
  EXPECT_TRUE(l.unfinished_checkouts().empty());
  CheckoutFilter f;
  f.state = "completed";
  EXPECT_EQ(l.checkouts(f).size(), 1u);
  f.state = "executing";
  EXPECT_TRUE(l.checkouts(f).empty());
}

TEST(Ledger, IdempotencyKeysMapToTheirCheckout) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"n", 1}}, "EUR", std::string("k1"), "h1");
  auto r = l.find_idempotency_key("", "k1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->checkout_id, id);
  EXPECT_EQ(r->request_hash, "h1");
  EXPECT_FALSE(l.find_idempotency_key("", "k2"));
  EXPECT_THROW(l.create_checkout("lane-1", {{"n", 2}}, "EUR", std::string("k1"), "h2"), LedgerError);
}

TEST(Ledger, SeedsTheCatalogueAndNamesBadEntries) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  std::ofstream(dir / "cat.json") << R"({"items":[{"gtin":"5012345678900","name":"Soap","price_cents":199}]})";
  EXPECT_EQ(l.seed_catalogue(dir / "cat.json", "EUR"), 1);
  auto p = l.product("05012345678900");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->name, "Soap");
  EXPECT_EQ(p->price_cents, 199);
  std::ofstream(dir / "bad.json") << R"([{"gtin":"5012345678900","name":"Soap","price_cents":"1.99"}])";
  try {
    l.seed_catalogue(dir / "bad.json", "EUR");
    FAIL();
  } catch (const LedgerError& e) {
    EXPECT_THAT(e.what(), HasSubstr("entry 0"));
  }
}

TEST(Ledger, KeepsAPacksSizeWhenTheCatalogueGivesIt) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  std::ofstream(dir / "cat.json")
      << R"([{"gtin":"5012345678900","name":"Plasters","price_cents":649,
      "pack_mm":[85,55,9]},{"gtin":"5012345000213","name":"Soap","price_cents":199}])";
  EXPECT_EQ(l.seed_catalogue(dir / "cat.json", "EUR"), 2);
  const auto plasters = l.product("05012345678900");
  ASSERT_TRUE(plasters && plasters->pack_mm);
  EXPECT_EQ(*plasters->pack_mm, (std::array<int64_t, 3>{85, 55, 9}));
  const auto soap = l.product("05012345000213");
  ASSERT_TRUE(soap);
  EXPECT_FALSE(soap->pack_mm);
  // A product updated without a size loses the old one: the catalogue is the truth.
  l.upsert_product({"05012345678900", "Plasters", 699, "EUR", std::nullopt});
  EXPECT_FALSE(l.product("05012345678900")->pack_mm);
  for (const char* bad : {R"([85,55])", R"([85,55,0])", R"([85,"55",9])", R"([85.5,55,9])"}) {
    std::ofstream(dir / "bad.json")
        << R"([{"gtin":"5012345678900","name":"P","price_cents":1,"pack_mm":)" << bad << "}]";
    try {
      l.seed_catalogue(dir / "bad.json", "EUR");
      ADD_FAILURE() << bad;
    } catch (const LedgerError& e) {
      EXPECT_THAT(e.what(), HasSubstr("entry 0: pack_mm")) << bad;
    }
  }
}

}  // namespace
}  // namespace checkout::ledger
