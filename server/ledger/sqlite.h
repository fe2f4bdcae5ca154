// A thin RAII layer over the SQLite C API: a connection, a prepared statement,
// errors as exceptions that carry SQLite's message and the SQL that failed.
#ifndef CHECKOUT_SERVER_LEDGER_SQLITE_H_
#define CHECKOUT_SERVER_LEDGER_SQLITE_H_

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

namespace checkout::ledger {

/// A ledger operation failed; what() names the file or statement and SQLite's reason.
class LedgerError : public std::runtime_error {
 public:
  explicit LedgerError(const std::string& what, int sqlite_code = 0)
      : std::runtime_error(what), code_(sqlite_code) {}
  /// SQLite's extended result code, 0 when the error is not SQLite's.
  int sqlite_code() const { return code_; }
  /// True when the storage failed (disk full, read-only, I/O error, locked), not
  /// the request: retrying later, or elsewhere, may succeed.
  bool storage_failure() const;

 private:
  int code_;
};

class Statement;

/// One SQLite connection, configured for the ledger on open (WAL, synchronous=FULL,
/// foreign keys, recursive triggers, busy timeout): these pragmas, all but WAL, do
/// not persist in the file, so every connection sets them.
class Connection {
 public:
  /// @throws LedgerError when the file cannot be opened or is not a database, or,
  ///   for a read-write open, when SQLite could only open it read-only (a file or
  ///   folder this user may not write, a read-only filesystem): SQLite would
  ///   otherwise fall back to read-only silently and every write fail later.
  Connection(const std::filesystem::path& file, bool read_only);
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  /// Runs one or more statements without results. @throws LedgerError.
  void exec(std::string_view sql);
  /// A statement for `sql`. Statements are compiled once per connection and reused
  /// (the ledger's reads run the same few statements thousands of times a second);
  /// `sql` should bind its values rather than embed them, or each text is a new
  /// entry (at most kStatementCache are kept; beyond that they are compiled per call).
  /// @throws LedgerError when `sql` does not compile.
  Statement prepare(std::string_view sql);
  static constexpr std::size_t kStatementCache = 64;
  int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
  sqlite3* raw() const { return db_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  struct Cached {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;  // a Statement holds it now; a second user compiles its own
  };
  std::filesystem::path file_;
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, Cached> cache_;  // node-based: &in_use stays valid
};

/// A prepared statement; bind with 1-based indices, step, read columns 0-based.
class Statement {
 public:
  /// Compiles `sql` for this statement alone. @throws LedgerError.
  Statement(sqlite3* db, std::string_view sql);
  /// Uses a connection's cached `stmt`; the destructor resets it and clears `*in_use`.
  Statement(sqlite3* db, sqlite3_stmt* stmt, bool* in_use) : db_(db), stmt_(stmt), in_use_(in_use) {}
  Statement(Statement&& o) noexcept : db_(o.db_), stmt_(o.stmt_), in_use_(o.in_use_) {
    o.stmt_ = nullptr;
    o.in_use_ = nullptr;
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  Statement& bind(int i, int64_t v);
  Statement& bind(int i, std::string_view v);
  Statement& bind(int i, std::nullopt_t);
  Statement& bind(int i, const std::optional<int64_t>& v);
  Statement& bind(int i, const std::optional<std::string>& v);
  /// True while a row is available. @throws LedgerError (incl. trigger refusals).
  bool step();
  /// Runs to completion, for statements without results.
  void run();

  int64_t int64(int col) const { return sqlite3_column_int64(stmt_, col); }
  std::string text(int col) const;
  bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::optional<int64_t> opt_int64(int col) const;
  std::optional<std::string> opt_text(int col) const;

 private:
  [[noreturn]] void fail(const char* what) const;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  bool* in_use_ = nullptr;  // set for a cached statement: reset, not finalized
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back by the destructor unless committed.
/// IMMEDIATE takes the write lock up front, so busy_timeout applies and a writer
/// never fails half-way with SQLITE_BUSY on lock upgrade.
class Transaction {
 public:
  explicit Transaction(Connection& c);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Connection& c_;
  bool done_ = false;
};

}  // namespace checkout::ledger

#endif  // CHECKOUT_SERVER_LEDGER_SQLITE_H_
