// Reading a store's ledger in gseq batches with the rows its events made.
#include "replication/ledger_source.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include "server/replication/ledger_fill.h"

namespace checkout::replication {
namespace {

using nlohmann::json;

struct TempLedger {
  TempLedger() {
    dir =
        std::filesystem::temp_directory_path() / ("checkout-source-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    ledger = std::make_unique<ledger::Ledger>(dir / "l.db");
  }
  ~TempLedger() {
    ledger.reset();
    std::filesystem::remove_all(dir);
  }
  std::filesystem::path dir;
  std::unique_ptr<ledger::Ledger> ledger;
};

TEST(LedgerSource, BatchesCoverEveryEventOnceWithTheRowsTheyMade) {
  TempLedger t;
  const int64_t events = testing::fill_ledger(*t.ledger, 7);
  LedgerSource src(t.dir / "l.db");
  EXPECT_EQ(src.max_gseq(), events);
  int64_t cursor = 0, seen = 0, checkouts = 0, items = 0, failures = 0;
  while (true) {
    const Batch b = src.read(cursor, 5);
    if (b.hi == b.lo) break;
    EXPECT_EQ(b.lo, cursor);
    EXPECT_LE(b.events, 5);
    const json ev = json::parse(b.events_json);
    ASSERT_EQ(static_cast<int64_t>(ev.size()), b.events);
    for (const auto& e : ev) {
      EXPECT_GT(e["gseq"].get<int64_t>(), b.lo);
      EXPECT_LE(e["gseq"].get<int64_t>(), b.hi);
      EXPECT_TRUE(e["payload"].is_object());
      EXPECT_EQ(e["lane"], "lane-1");
    }
    EXPECT_EQ(b.last_event_at, src.event_at(b.hi));
    checkouts += static_cast<int64_t>(json::parse(b.checkouts_json).size());
    for (const auto& li : json::parse(b.line_items_json)) {
      EXPECT_GT(li["gseq"].get<int64_t>(), b.lo);
      EXPECT_LE(li["gseq"].get<int64_t>(), b.hi);
      ++items;
    }
    for (const auto& f : json::parse(b.failures_json)) {
      EXPECT_TRUE(f["needs_attention"].is_boolean());
      ++failures;
    }
    seen += b.events;
    cursor = b.hi;
  }
  EXPECT_EQ(seen, events);
  EXPECT_EQ(checkouts, 7);
  EXPECT_EQ(items, 1 + 2 + 3 + 4 + 1 + 2 + 3 + 2);  // 16 sold, voids for i = 0 and 5
  EXPECT_EQ(failures, 3);                           // i = 0, 3, 6
}

TEST(LedgerSource, AnEmptyLedgerAndOneCaughtUpGiveEmptyBatches) {
  TempLedger t;
  LedgerSource src(t.dir / "l.db");
  EXPECT_EQ(src.max_gseq(), 0);
  Batch b = src.read(0, 100);
  EXPECT_EQ(b.hi, b.lo);
  EXPECT_EQ(b.events_json, "[]");
  testing::fill_ledger(*t.ledger, 1);
  b = src.read(src.max_gseq(), 100);
  EXPECT_EQ(b.events, 0);
  EXPECT_EQ(src.event_at(999), "");
}

TEST(LedgerSource, NamesAFileThatIsNotALedger) {
  EXPECT_THROW(LedgerSource("/nonexistent/dir/ledger.db"), ledger::LedgerError);
}

}  // namespace
}  // namespace checkout::replication
