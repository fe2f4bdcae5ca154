// Regression tests for the ledger findings of the attack run (issue 13).

#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ledger/ledger.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::ledger {
namespace {

using ::testing::HasSubstr;
using testing::item;
using testing::TempDir;

// Runs SQL on a plain connection, as the sqlite3 shell would: no
// recursive_triggers, nothing checkoutd sets. Returns SQLite's error or "".
std::string plain_exec(const std::filesystem::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  std::string out = rc == SQLITE_OK ? "" : (err ? err : "error");
  sqlite3_free(err);
  sqlite3_close(db);
  return out;
}

// Finding 14: INSERT OR REPLACE from a connection without recursive_triggers
// rewrote a line item's price to 0.
TEST(LedgerHardening, ReplaceFromAPlainConnectionIsRefused) {
  TempDir dir;
  const auto file = dir / "ledger.db";
  std::string id;
  {
    Ledger l(file);
    id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::string("k"), "h", "pos-1");
    l.append_line_item(id, item("05012345678900", 499));
    l.append_failure(id, "missed", "closed on nothing", false);
  }
  const std::string replace_price =
      "INSERT OR REPLACE INTO line_items (id, checkout_id, line_no, event_seq, gtin14, symbology, "
      "raw_text, name, "
      "price_cents, voids_line, at) SELECT id, checkout_id, line_no, event_seq, gtin14, symbology, "
      "raw_text, name, 0, "
      "voids_line, at FROM line_items";
  EXPECT_THAT(plain_exec(file, replace_price), HasSubstr("append-only"));
  EXPECT_THAT(plain_exec(file, "INSERT OR REPLACE INTO events SELECT * FROM events"),
              HasSubstr("append-only"));
  EXPECT_THAT(plain_exec(file, "INSERT OR REPLACE INTO checkouts SELECT * FROM checkouts"),
              HasSubstr("append-only"));
  EXPECT_THAT(plain_exec(file, "INSERT OR REPLACE INTO failures SELECT * FROM failures"),
              HasSubstr("append-only"));
  EXPECT_THAT(
      plain_exec(file, "INSERT OR REPLACE INTO idempotency_keys SELECT * FROM idempotency_keys"),
      HasSubstr("append-only"));
  EXPECT_THAT(
      plain_exec(file,
                 "INSERT INTO line_items SELECT * FROM line_items WHERE true ON CONFLICT DO UPDATE "
                 "SET price_cents = 0"),
      HasSubstr("append-only"));
  Ledger l(file);
  const auto items = l.line_items(id);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].price_cents, 499);
}

// Finding 11: idempotency keys were global: another POS reusing a key got the
// first POS's checkout replayed.
TEST(LedgerHardening, IdempotencyKeysArePerPrincipal) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto a = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::string("key-1"),
                                   "hash-a", "pos-1");
  EXPECT_FALSE(l.find_idempotency_key("pos-2", "key-1"));
  const auto b = l.create_checkout("lane-2", {{"lane", "lane-2"}}, "EUR", std::string("key-1"),
                                   "hash-b", "pos-2");
  ASSERT_TRUE(l.find_idempotency_key("pos-1", "key-1"));
  EXPECT_EQ(l.find_idempotency_key("pos-1", "key-1")->checkout_id, a);
  EXPECT_EQ(l.find_idempotency_key("pos-2", "key-1")->checkout_id, b);
  // Finding 16: who started a checkout is recorded.
  EXPECT_EQ(l.checkout(a)->started_by, "pos-1");
  EXPECT_EQ(l.events(b, 0)[0].payload["by"], "pos-2");
}

// Finding 9: invalid UTF-8 from a plugin, or a report that is not JSON, threw in
// the ledger and aborted the checkout with the item in the hand.
TEST(LedgerHardening, InvalidUtf8AndUnparsedJsonAreStoredSanitised) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  const std::string truncated = "caf\xC3";         // a two-byte sequence cut short
  const std::string latin1 = "Code128 \xE9t\xE9";  // Latin-1, not UTF-8
  nlohmann::json payload{{"reads", {{{"text", truncated}}, {{"text", latin1}}}},
                         {"report", nlohmann::json::parse("{not json", nullptr, false)}};
  Event e;
  ASSERT_NO_THROW(e = l.append_event(id, "scan.view", payload));
  EXPECT_EQ(e.payload["reads"][0]["text"], "caf\xEF\xBF\xBD");
  EXPECT_EQ(e.payload["reads"][1]["text"], "Code128 \xEF\xBF\xBDt\xEF\xBF\xBD");
  EXPECT_TRUE(e.payload["report"].is_null());
  LineItemInput li = item("05012345678900", 499);
  li.raw_text = latin1;
  li.symbology = truncated;
  li.details = {{"raw", latin1}};
  ASSERT_NO_THROW(l.append_line_item(id, li));
  ASSERT_NO_THROW(l.append_failure(id, truncated, latin1, false));
  const auto items = l.line_items(id);
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0].raw_text, "Code128 \xEF\xBF\xBDt\xEF\xBF\xBD");
  EXPECT_EQ(items[0].symbology, "caf\xEF\xBF\xBD");
  // Everything read back prints as JSON.
  for (const auto& ev : l.events(id, 0)) EXPECT_NO_THROW(ev.payload.dump());
}

TEST(LedgerHardening, ValidUtf8PassesUnchanged) {
  for (const std::string s : {"", "plain",
                              "Gr\xC3\xBC\xC3\x9F"
                              "e",
                              "\xE2\x82\xAC 4.99", "\xF0\x9F\x98\x80"})
    EXPECT_EQ(valid_utf8(s), s);
  EXPECT_EQ(valid_utf8("\xED\xA0\x80"), "\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD")
      << "a UTF-16 surrogate is not UTF-8";
  EXPECT_EQ(valid_utf8("\xC0\xAF"), "\xEF\xBF\xBD\xEF\xBF\xBD")
      << "an overlong encoding is not UTF-8";
}

// Finding 4 (bounded cancel): a plugin call abandoned as hung may return later;
// the checkout it belonged to is finished and must take nothing more.
TEST(LedgerHardening, AFinishedCheckoutTakesNoMoreEvents) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  l.append_event(id, "checkout.state", {{"state", "aborted"}});
  EXPECT_THROW(l.append_event(id, "grasp.planned", {}), LedgerError);
  EXPECT_THROW(l.append_line_item(id, item("05012345678900", 499)), LedgerError);
  EXPECT_EQ(l.line_items(id).size(), 0u);
}

// Finding 3: opened read-write on a file it may not write, SQLite silently fell
// back to read-only and every later write failed.
TEST(LedgerHardening, ReadOnlyFileFailsLoudlyOnOpen) {
  TempDir dir;
  const auto file = dir / "ledger.db";
  { Ledger l(file); }
  std::filesystem::permissions(file, std::filesystem::perms::owner_read |
                                         std::filesystem::perms::group_read |
                                         std::filesystem::perms::others_read);
  std::filesystem::permissions(
      dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::group_read |
                      std::filesystem::perms::group_exec | std::filesystem::perms::others_read |
                      std::filesystem::perms::others_exec);
  // root may write any file: open it as nobody, in a child.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(10);
    try {
      Ledger l(file);
      ::_exit(1);  // opened: the bug
    } catch (const LedgerError& e) {
      const std::string what = e.what();
      ::_exit(what.find("read-only") != std::string::npos && e.sqlite_code() == SQLITE_READONLY
                  ? 0
                  : 2);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "1: opened silently read-only; 2: unclear error; 10: cannot drop root";
}

// Findings 3 and 5: with a full disk every write fails; that must be a
// LedgerError that says so (storage_failure), health must say the ledger cannot
// be written, and once space is back writes work again.
TEST(LedgerHardening, FullDiskFailsWritesCleanlyAndHealthSaysSo) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  EXPECT_TRUE(l.health().writable);
  // No file of this process may grow: what a full disk looks like to SQLite.
  ::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit none = old;
  none.rlim_cur = 0;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &none), 0);
  bool storage_failure = false;
  try {
    for (int i = 0; i < 200; ++i) l.append_event(id, "filler", {{"pad", std::string(4000, 'x')}});
  } catch (const LedgerError& e) {
    storage_failure = e.storage_failure();
  }
  const LedgerHealth full = l.health();
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  EXPECT_TRUE(storage_failure);
  EXPECT_TRUE(full.readable);
  EXPECT_FALSE(full.writable);
  EXPECT_THAT(full.message, HasSubstr("writes fail"));
  EXPECT_NO_THROW(l.append_event(id, "after", {}));
  EXPECT_TRUE(l.health().writable);
}

// Finding 8: every health probe ran PRAGMA quick_check (0.83 s on 520 MB).
TEST(LedgerHardening, QuickCheckRunsOncePerIntervalWhateverTheProbes) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(l.healthy());
  EXPECT_EQ(l.quick_checks_run(), 1);
  l.set_quick_check_interval(std::chrono::milliseconds(0));
  EXPECT_TRUE(l.healthy());
  EXPECT_EQ(l.quick_checks_run(), 2);
}

// Finding 15: checkout_id=X&limit=1 ignored the limit.
TEST(LedgerHardening, ItemsOfOneCheckoutHonourTheLimit) {
  TempDir dir;
  Ledger l(dir / "ledger.db");
  const auto id = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  const auto other = l.create_checkout("lane-1", {{"lane", "lane-1"}}, "EUR", std::nullopt, "");
  for (int i = 0; i < 3; ++i) l.append_line_item(id, item("05012345678900", 100 + i));
  l.append_line_item(other, item("05012345678900", 7));
  TimeFilter f;
  f.checkout_id = id;
  f.limit = 1;
  const auto one = l.line_items(f);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].checkout_id, id);
  EXPECT_EQ(one[0].line_no, 3) << "newest first";
  f.limit = 10;
  EXPECT_EQ(l.line_items(f).size(), 3u);
}

}  // namespace
}  // namespace checkout::ledger
