// A thin RAII layer over libpq: a connection, a result, errors as exceptions that
// carry PostgreSQL's message and SQLSTATE. The connection string itself never
// appears in a message (it may hold a password).
#ifndef CHECKOUT_SERVER_REPLICATION_PG_H_
#define CHECKOUT_SERVER_REPLICATION_PG_H_

#include <libpq-fe.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace checkout::replication {

/// A PostgreSQL operation failed. sqlstate() is "" when the connection failed or
/// was lost (nothing reached the server, or the answer did not come back).
class PgError : public std::runtime_error {
 public:
  PgError(const std::string& what, std::string sqlstate)
      : std::runtime_error(what), sqlstate_(std::move(sqlstate)) {}
  const std::string& sqlstate() const { return sqlstate_; }
  /// True when the server refused the statement (a constraint, a trigger, a
  /// permission), as opposed to the link failing: retrying will not help.
  bool refused() const {
    return !sqlstate_.empty() && sqlstate_.rfind("08", 0) != 0 && sqlstate_ != "57P01";
  }

 private:
  std::string sqlstate_;
};

/// One query's rows. Values are text; NULL reads as std::nullopt.
class PgResult {
 public:
  explicit PgResult(PGresult* r) : r_(r) {}
  PgResult(PgResult&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;
  ~PgResult() { PQclear(r_); }

  int rows() const { return PQntuples(r_); }
  int64_t affected() const;
  bool is_null(int row, int col) const { return PQgetisnull(r_, row, col) != 0; }
  std::string text(int row, int col) const { return PQgetvalue(r_, row, col); }
  std::optional<std::string> opt_text(int row, int col) const;
  int64_t int64(int row, int col) const;

 private:
  PGresult* r_;
};

/// One connection. Not thread-safe: one owner thread.
class PgConnection {
 public:
  /// Connects with `conninfo` (key=value or a postgresql:// URI). Defaults that the
  /// string may override: connect_timeout=5 s, tcp_user_timeout=15 s, keepalives,
  /// so a vanished server is noticed instead of waited on for ever.
  /// @throws PgError naming libpq's reason (never the string itself).
  PgConnection(const std::string& conninfo, const std::string& application_name);
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;
  ~PgConnection();

  /// Runs `sql` with text parameters ($1, $2, ...). @throws PgError.
  PgResult exec(const std::string& sql, const std::vector<std::optional<std::string>>& params = {});
  /// Runs one or more statements without parameters (a migration file). @throws PgError.
  void exec_script(const std::string& sql);
  bool ok() const { return PQstatus(c_) == CONNECTION_OK; }
  PGconn* raw() const { return c_; }

 private:
  PGconn* c_ = nullptr;
};

/// BEGIN ... COMMIT, rolled back by the destructor unless committed.
class PgTransaction {
 public:
  explicit PgTransaction(PgConnection& c) : c_(c) { c_.exec("BEGIN"); }
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  ~PgTransaction();
  void commit();

 private:
  PgConnection& c_;
  bool done_ = false;
};

}  // namespace checkout::replication

#endif  // CHECKOUT_SERVER_REPLICATION_PG_H_
