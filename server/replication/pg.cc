#include "replication/pg.h"

namespace checkout::replication {
namespace {

std::string trimmed(const char* msg) {
  std::string s = msg ? msg : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

[[noreturn]] void fail_result(PGconn* c, PGresult* r, const std::string& what) {
  const char* state = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string msg = trimmed(r ? PQresultErrorMessage(r) : PQerrorMessage(c));
  if (msg.empty()) msg = trimmed(PQerrorMessage(c));
  std::string sqlstate = state ? state : "";
  PQclear(r);
  // A server-side statement error with the connection now gone is a lost link.
  if (PQstatus(c) != CONNECTION_OK) sqlstate.clear();
  throw PgError(what + ": " + msg, sqlstate);
}

}  // namespace

int64_t PgResult::affected() const {
  const char* n = PQcmdTuples(r_);
  return n && *n ? std::stoll(n) : 0;
}

std::optional<std::string> PgResult::opt_text(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return text(row, col);
}

int64_t PgResult::int64(int row, int col) const {
  if (is_null(row, col)) return 0;
  return std::stoll(PQgetvalue(r_, row, col));
}

PgConnection::PgConnection(const std::string& conninfo, const std::string& application_name) {
  // The caller's string comes last, so whatever it sets wins over these defaults.
  const char* keys[] = {"connect_timeout",
                        "tcp_user_timeout",
                        "keepalives",
                        "keepalives_idle",
                        "keepalives_interval",
                        "keepalives_count",
                        "application_name",
                        "dbname",
                        nullptr};
  const char* values[] = {
      "5", "15000", "1", "10", "5", "2", application_name.c_str(), conninfo.c_str(), nullptr};
  c_ = PQconnectdbParams(keys, values, 1);
  if (!c_) throw PgError("PostgreSQL: out of memory", "");
  // NOTICEs ("truncate cascades ...") would go to stderr, outside checkoutd's log.
  PQsetNoticeProcessor(
      c_, [](void*, const char*) {}, nullptr);
  if (PQstatus(c_) != CONNECTION_OK) {
    const std::string msg = trimmed(PQerrorMessage(c_));
    PQfinish(c_);
    c_ = nullptr;
    throw PgError("cannot connect to the central database: " + msg, "");
  }
}

PgConnection::~PgConnection() {
  if (c_) PQfinish(c_);
}

PgResult PgConnection::exec(const std::string& sql,
                            const std::vector<std::optional<std::string>>& params) {
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const auto& p : params) values.push_back(p ? p->c_str() : nullptr);
  PGresult* r = PQexecParams(c_, sql.c_str(), static_cast<int>(values.size()), nullptr,
                             values.data(), nullptr, nullptr, 0);
  const auto st = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
    const std::string head = sql.substr(0, sql.find_first_of("\n("));
    fail_result(c_, r, "PostgreSQL: " + head);
  }
  return PgResult(r);
}

void PgConnection::exec_script(const std::string& sql) {
  PGresult* r = PQexec(c_, sql.c_str());
  const auto st = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) fail_result(c_, r, "PostgreSQL script");
  PQclear(r);
}

PgTransaction::~PgTransaction() {
  if (done_ || !c_.ok()) return;
  try {
    c_.exec("ROLLBACK");
  } catch (const PgError&) {
    // The link is gone; the server rolls back an unfinished transaction itself.
  }
}

void PgTransaction::commit() {
  c_.exec("COMMIT");
  done_ = true;
}

}  // namespace checkout::replication
