// checkout-chain: head office's tool over the chain's central database.
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ledger/sqlite.h"
#include "replication/central.h"
#include "replication/chain_queries.h"
#include "replication/ledger_source.h"
#include "replication/pg.h"
#include "replication/settings.h"
#include "replication/shipper.h"

namespace {

using namespace checkout::replication;
using nlohmann::json;

const char* kUsage = R"(checkout-chain: the chain's central ledger (PostgreSQL).

Usage: checkout-chain [--db-file FILE] [--json] COMMAND [options]

The connection string (libpq key=value or postgresql:// URI) is read from
--db-file FILE, else from the environment variable CHECKOUT_CENTRAL_DB.

Commands:
  migrate                         create or update the central schema
  stores                          every store's cursor and last batch
  totals [--store S] [--since YYYY-MM-DD] [--until YYYY-MM-DD]
                                  sales by store and UTC day (until exclusive)
  lag --store S [--ledger FILE]   how far the store's central copy is behind
                                  (events and seconds; exact with its ledger file)
  verify --store S --ledger FILE  compare the store's SQLite ledger with its
                                  central copy: counts and a SHA-256 over events

Exit codes: 0 ok, 1 verify found a difference, 2 bad usage, 3 database error.
)";

struct Args {
  std::optional<std::string> db_file, store, ledger, since, until;
  bool as_json = false;
  std::string command;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "checkout-chain: " << msg << " (see --help)\n";
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  std::vector<std::string> v(argv + 1, argv + argc);
  auto value = [&](size_t& i) {
    if (i + 1 >= v.size()) usage_error("option " + v[i] + " needs a value");
    return v[++i];
  };
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string& s = v[i];
    if (s == "--help" || s == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (s == "--db-file")
      a.db_file = value(i);
    else if (s == "--json")
      a.as_json = true;
    else if (s == "--store")
      a.store = value(i);
    else if (s == "--ledger")
      a.ledger = value(i);
    else if (s == "--since")
      a.since = value(i);
    else if (s == "--until")
      a.until = value(i);
    else if (s.rfind("--", 0) == 0)
      usage_error("unknown option '" + s + "'");
    else if (a.command.empty())
      a.command = s;
    else
      usage_error("unexpected argument '" + s + "'");
  }
  if (a.command.empty()) usage_error("no command");
  if (a.store && !is_store_id(*a.store))
    usage_error("--store: '" + *a.store + "' is not a store id");
  return a;
}

std::string conninfo(const Args& a) {
  Settings s;
  s.store_id = "tool";
  if (a.db_file) s.connection_file = *a.db_file;
  return resolve_conninfo(s);
}

int run(const Args& a) {
  PgConnection db(conninfo(a), "checkout-chain");
  if (a.command == "migrate") {
    const int before = central_version(db);
    const int after = migrate_central(db);
    if (a.as_json)
      std::cout << json{{"from", before}, {"to", after}}.dump() << "\n";
    else
      std::cout << "central schema: version " << before << " -> " << after << "\n";
    return 0;
  }
  if (a.command == "stores") {
    json out = json::array();
    for (const auto& c : store_cursors(db)) {
      if (a.as_json)
        out.push_back({{"store_id", c.store_id},
                       {"last_gseq", c.last_gseq},
                       {"last_event_at", c.last_event_at},
                       {"batches", c.batches},
                       {"updated_at", c.updated_at},
                       {"seconds_since_update", c.seconds_since_update}});
      else
        std::cout << std::left << std::setw(20) << c.store_id << " gseq " << std::setw(10)
                  << c.last_gseq << " last event "
                  << (c.last_event_at.empty() ? "-" : c.last_event_at) << "  batches " << c.batches
                  << "  updated " << c.updated_at << "\n";
    }
    if (a.as_json) std::cout << out.dump(2) << "\n";
    return 0;
  }
  if (a.command == "totals") {
    json out = json::array();
    const auto rows = totals_by_store_day(db, {a.store, a.since, a.until});
    if (!a.as_json)
      std::cout << "store                day         cur  checkouts     items         total\n";
    for (const auto& r : rows) {
      if (a.as_json)
        out.push_back({{"store_id", r.store_id},
                       {"day", r.day},
                       {"currency", r.currency},
                       {"checkouts", r.checkouts},
                       {"items", r.items},
                       {"total_cents", r.total_cents},
                       {"unpriced_items", r.unpriced_items}});
      else
        std::cout << std::left << std::setw(20) << r.store_id << " " << r.day << "  " << r.currency
                  << std::right << std::setw(11) << r.checkouts << std::setw(10) << r.items
                  << std::setw(11) << r.total_cents / 100 << "." << std::setw(2)
                  << std::setfill('0') << r.total_cents % 100 << std::setfill(' ') << "\n";
    }
    if (a.as_json) std::cout << out.dump(2) << "\n";
    return 0;
  }
  if (a.command == "lag") {
    if (!a.store) usage_error("lag needs --store");
    const auto c = store_cursor(db, *a.store);
    if (!c) {
      std::cerr << "checkout-chain: store '" << *a.store
                << "' has never shipped to this database\n";
      return 1;
    }
    json out = {{"store_id", c->store_id},
                {"central_gseq", c->last_gseq},
                {"last_event_at", c->last_event_at},
                {"seconds_since_last_batch", c->seconds_since_update}};
    if (a.ledger) {
      LedgerSource src(*a.ledger);
      const int64_t local = src.max_gseq();
      out["local_gseq"] = local;
      out["lag_events"] = local - c->last_gseq;
      double age = 0;
      if (local > c->last_gseq) {
        const auto at = src.event_at(c->last_gseq + 1);
        age = std::chrono::duration<double>(std::chrono::system_clock::now() -
                                            checkout::replication::parse_iso_utc(at))
                  .count();
      }
      out["lag_seconds"] = age;
    }
    if (a.as_json)
      std::cout << out.dump(2) << "\n";
    else
      for (const auto& [k, v] : out.items())
        std::cout << std::left << std::setw(26) << k << v << "\n";
    return 0;
  }
  if (a.command == "verify") {
    if (!a.store || !a.ledger) usage_error("verify needs --store and --ledger");
    const auto rep = verify_store(db, *a.store, *a.ledger);
    if (a.as_json) {
      std::cout << rep.to_json().dump(2) << "\n";
    } else {
      std::cout << "store " << rep.store_id << ": compared gseq 1.." << rep.central_gseq
                << " (ledger ends at " << rep.local_gseq << ")\n"
                << "  events     " << rep.local.events << " / " << rep.central.events << "\n"
                << "  checkouts  " << rep.local.checkouts << " / " << rep.central.checkouts << "\n"
                << "  line_items " << rep.local.line_items << " / " << rep.central.line_items
                << "\n"
                << "  failures   " << rep.local.failures << " / " << rep.central.failures << "\n"
                << "  sha256     " << rep.local_hash << "\n"
                << "             " << rep.central_hash << "\n";
      for (const auto& p : rep.problems) std::cout << "  DIFFERS: " << p << "\n";
      std::cout << (rep.agree() ? "agree\n" : "DISAGREE\n");
    }
    return rep.agree() ? 0 : 1;
  }
  usage_error("unknown command '" + a.command + "'");
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  try {
    return run(a);
  } catch (const PgError& e) {
    std::cerr << "checkout-chain: " << e.what() << "\n";
    return 3;
  } catch (const checkout::ledger::LedgerError& e) {
    std::cerr << "checkout-chain: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "checkout-chain: " << e.what() << "\n";
    return 3;
  }
}
