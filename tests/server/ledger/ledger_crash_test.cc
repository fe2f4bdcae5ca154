// Kills a writer process with SIGKILL at random points in a stream of ledger
// writes, then checks what SQLite's own crash tests check: the file passes
// integrity_check and every write acknowledged before the kill is there.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>
#include <string>

#include "ledger/ledger.h"
#include "server/ledger/ledger_test_util.h"

namespace checkout::ledger {
namespace {

// Child: one checkout, then line items forever; after each COMMIT returns, one
// line "ack <line_no>" on the pipe. Never returns.
[[noreturn]] void writer_child(const std::filesystem::path& file, int out_fd) {
  try {
    Ledger l(file);
    const std::string id = l.create_checkout("lane-crash", {{"crash", true}}, "EUR", std::nullopt, "");
    dprintf(out_fd, "id %s\n", id.c_str());
    for (int64_t n = 1;; ++n) {
      LineItemInput li;
      li.gtin14 = "05012345678900";
      li.symbology = "EAN-13";
      li.raw_text = "5012345678900";
      li.price_cents = n;
      const Event e = l.append_line_item(id, li);
      dprintf(out_fd, "ack %lld\n", static_cast<long long>(e.payload["line_no"].get<int64_t>()));
    }
  } catch (const std::exception& e) {
    dprintf(out_fd, "error %s\n", e.what());
  }
  _exit(3);
}

TEST(LedgerCrash, SigkillMidStreamLosesNoAcknowledgedWrite) {
  testing::TempDir dir;
  const auto file = dir / "ledger.db";
  std::mt19937 rng(20261214);
  constexpr int kRounds = 60;
  int64_t total_acked = 0;
  for (int round = 0; round < kRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      close(fds[0]);
      writer_child(file, fds[1]);
    }
    close(fds[1]);
    FILE* in = fdopen(fds[0], "r");
    // Kill after a random number of acknowledgements, then a random extra delay so
    // the kill lands anywhere inside the next transaction.
    const int kill_after = std::uniform_int_distribution<int>(0, 25)(rng);
    const int extra_us = std::uniform_int_distribution<int>(0, 3000)(rng);
    std::string id;
    std::set<int64_t> acked;
    char line[512];
    while (fgets(line, sizeof line, in)) {
      char word[16] = {0};
      char arg[480] = {0};
      if (std::sscanf(line, "%15s %479s", word, arg) != 2) continue;
      if (std::string(word) == "id") id = arg;
      if (std::string(word) == "error") FAIL() << "writer failed: " << line;
      if (std::string(word) == "ack") acked.insert(std::stoll(arg));
      if (!id.empty() && static_cast<int>(acked.size()) >= kill_after) break;
    }
    usleep(extra_us);
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    // Acks already in the pipe were acknowledged before the kill too.
    while (fgets(line, sizeof line, in)) {
      long long n = 0;
      if (std::sscanf(line, "ack %lld", &n) == 1) acked.insert(n);
    }
    fclose(in);
    if (id.empty()) continue;  // killed before the checkout committed: nothing acknowledged

    Ledger l(file);
    Connection c(file, true);
    auto ic = c.prepare("PRAGMA integrity_check");
    ASSERT_TRUE(ic.step());
    ASSERT_EQ(ic.text(0), "ok") << "round " << round;
    std::set<int64_t> present;
    for (const auto& li : l.line_items(id)) present.insert(li.line_no);
    for (int64_t n : acked) ASSERT_TRUE(present.count(n)) << "round " << round << ": acked line " << n << " lost";
    // Each line item has its event, in the same transaction.
    for (const auto& e : l.events(id, 0))
      if (e.type == "item.added") EXPECT_TRUE(present.count(e.payload["line_no"].get<int64_t>()));
    total_acked += static_cast<int64_t>(acked.size());
  }
  RecordProperty("acknowledged_writes", std::to_string(total_acked));
  EXPECT_GT(total_acked, kRounds);  // the test really exercised acknowledged writes
}

}  // namespace
}  // namespace checkout::ledger
