#pragma once

// A gtest fixture: a TempPostgres with a fresh database, a store's SQLite ledger
// in a temp folder, and a superuser connection.

#include <gtest/gtest.h>

#include <memory>

#include "ledger/ledger.h"
#include "replication/central.h"
#include "replication/pg.h"
#include "server/replication/temp_postgres.h"

namespace checkout::replication::testing {

class PgTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!postgres_bin_dir()) GTEST_SKIP() << kNoPostgres;
    pg_ = std::make_unique<TempPostgres>();
    PgConnection admin(pg_->conninfo("postgres"), "test");
    admin.exec("CREATE DATABASE chain");
    conninfo_ = pg_->conninfo("chain");
    db_ = std::make_unique<PgConnection>(conninfo_, "test");
    ledger_file_ = pg_->root() / "store.db";
    ledger_ = std::make_unique<ledger::Ledger>(ledger_file_);
  }
  void TearDown() override {
    db_.reset();
    ledger_.reset();
    pg_.reset();
  }

  int64_t count(const std::string& sql) { return db_->exec(sql).int64(0, 0); }

  std::unique_ptr<TempPostgres> pg_;
  std::string conninfo_;
  std::unique_ptr<PgConnection> db_;
  std::filesystem::path ledger_file_;
  std::unique_ptr<ledger::Ledger> ledger_;
};

}  // namespace checkout::replication::testing
