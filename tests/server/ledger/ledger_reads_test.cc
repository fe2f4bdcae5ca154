// The ledger's reads for the API: one checkout as one snapshot, and query plans
// that search indexes (issue 15: the API's speed rests on them).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>

#include "ledger/ledger.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::ledger {
namespace {

using ::testing::HasSubstr;
using testing::item;
using testing::TempDir;

TEST(LedgerReads, CheckoutDetailHasEverythingTheSeparateReadsHave) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const std::string id =
      l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "", "pos-1");
  const std::string other =
      l.create_checkout("lane-2", {{"lane", "lane-2"}}, "EUR", std::nullopt, "");
  l.append_event(id, "grasp.planned", {{"artifact", "grasp-0002.png"}});
  l.append_event(id, "scan.view", {{"artifact", 7}});  // not a file name: not an artifact
  l.append_line_item(id, item("05012345678900", 499));
  l.append_line_item(other, item("04006381333931", 100));
  l.append_failure(id, "missed", "closed on nothing", false);
  l.append_event(id, "scan.view", {{"artifact", "crop-0006.png"}});
  const Event last = l.append_event(id, "robot.moved", {{"to", "bag"}});

  const auto d = l.checkout_detail(id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->summary.id, id);
  EXPECT_EQ(d->summary.started_by, "pos-1");
  EXPECT_EQ(d->summary.last_seq, last.seq);
  EXPECT_EQ(d->updated_at, last.at);
  EXPECT_EQ(d->summary.total_cents, 499);
  ASSERT_EQ(d->items.size(), 1u);
  EXPECT_EQ(d->items[0].gtin14, "05012345678900");
  ASSERT_EQ(d->failures.size(), 1u);
  EXPECT_EQ(d->failures[0].kind, "missed");
  ASSERT_EQ(d->artifacts.size(), 2u);
  EXPECT_EQ(d->artifacts[0].name, "grasp-0002.png");
  EXPECT_EQ(d->artifacts[0].event_type, "grasp.planned");
  EXPECT_EQ(d->artifacts[1].name, "crop-0006.png");
  EXPECT_EQ(d->artifacts[1].event_seq, last.seq - 1);

  EXPECT_EQ(d->items[0].line_no, l.line_items(id)[0].line_no);
  EXPECT_FALSE(l.checkout_detail("no-such-checkout"));
}

TEST(LedgerReads, EveryHotReadSearchesAnIndex) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  // A few rows so that ANALYZE-free plans are the ones a real ledger gets.
  const std::string id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  l.append_line_item(id, item("05012345678900", 499));
  l.append_failure(id, "missed", "closed on nothing", false);

  const auto plans = l.explain_reads();
  ASSERT_GE(plans.size(), 11u);
  for (const auto& p : plans) {
    std::string text;
    for (const auto& line : p.plan) text += "  " + line + "\n";
    std::cout << p.name << ":\n" << text;
    ASSERT_FALSE(p.plan.empty()) << p.name;
    for (const auto& line : p.plan) {
      // "SCAN x" without an index reads a whole table: a ledger of a year of sales.
      const bool scan = line.rfind("SCAN ", 0) == 0 && line.find("USING") == std::string::npos;
      EXPECT_FALSE(scan) << p.name << " scans a table:\n" << text << p.sql;
      // Every state event of the ledger is as bad as a scan.
      EXPECT_EQ(line.find("events_by_type (type=?)"), std::string::npos)
          << p.name << " walks every event of a type:\n"
          << text << p.sql;
    }
  }
}

TEST(LedgerReads, FailuresOfACheckoutUseTheirOwnIndex) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  for (const auto& p : l.explain_reads()) {
    if (p.name != "failures of a checkout") continue;
    std::string text;
    for (const auto& line : p.plan) text += line + "\n";
    EXPECT_THAT(text, HasSubstr("failures_by_checkout"));
    return;
  }
  FAIL() << "no plan for the failures of a checkout";
}

}  // namespace
}  // namespace checkout::ledger
