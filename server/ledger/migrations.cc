#include "ledger/migrations.h"

namespace checkout::ledger {

namespace {
int user_version(Connection& db) {
  auto s = db.prepare("PRAGMA user_version");
  s.step();
  return static_cast<int>(s.int64(0));
}
}  // namespace

int migrate(Connection& db, std::span<const Migration> migrations) {
  const int newest = migrations.empty() ? 0 : migrations.back().version;
  const int current = user_version(db);
  if (current > newest) {
    throw LedgerError("ledger " + db.file().string() + " has schema version " +
                      std::to_string(current) + ", newer than this checkoutd's " +
                      std::to_string(newest) + ": refusing to open it (upgrade checkoutd)");
  }
  for (const auto& m : migrations) {
    if (m.version <= current) continue;
    Transaction tx(db);
    // Another process may have migrated while we waited for the write lock.
    if (user_version(db) >= m.version) continue;
    try {
      db.exec(m.sql);
      db.exec("PRAGMA user_version = " + std::to_string(m.version));
    } catch (const LedgerError& e) {
      throw LedgerError("ledger " + db.file().string() + ": migration " + m.name + " failed: " + e.what(),
                        e.sqlite_code());
    }
    tx.commit();
  }
  return user_version(db);
}

}  // namespace checkout::ledger
