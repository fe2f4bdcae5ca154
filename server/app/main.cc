// checkoutd: loads the plugins, opens the ledger, runs the lanes and serves the API.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "app/api_adapter.h"
#include "app/config.h"
#include "app/log.h"
#include "checkout/lane_manager.h"
#include "http/server.h"
#include "ledger/ledger.h"
#include "plugin_host/plugin_host.h"
#include "replication/shipper.h"

namespace {

using checkout::app::Level;
using checkout::app::log;
using nlohmann::json;

int run(const checkout::app::Config& cfg) {
  checkout::app::set_log_level(checkout::app::parse_level(cfg.log_level));
  log(Level::info, "starting checkoutd", {{"version", CHECKOUT_VERSION}, {"pid", ::getpid()}});

  // Exit 3 for a ledger that cannot be opened for writing (read-only, corrupt,
  // newer schema): a restart cannot fix it, and the unit does not restart on 3.
  std::unique_ptr<checkout::ledger::Ledger> ledger;
  try {
    ledger = std::make_unique<checkout::ledger::Ledger>(cfg.ledger);
  } catch (const std::exception& e) {
    log(Level::error, "cannot open the ledger", {{"file", cfg.ledger.string()}, {"error", e.what()}});
    return 3;
  }
  if (cfg.catalogue) {
    try {
      const int n = ledger->seed_catalogue(*cfg.catalogue, cfg.currency);
      log(Level::info, "catalogue loaded", {{"file", cfg.catalogue->string()}, {"products", n}});
    } catch (const checkout::ledger::LedgerError& e) {
      if (!e.storage_failure()) {
        log(Level::error, "bad catalogue", {{"error", e.what()}});
        return 2;
      }
      // A full disk: serve what is there (health says the ledger cannot be written).
      log(Level::error, "cannot store the catalogue; serving with the products stored before",
          {{"error", e.what()}});
    }
  }
  log(Level::info, "ledger open", {{"file", cfg.ledger.string()}, {"schema_version", ledger->schema_version()}});

  // Shipping to the chain's database runs beside the store, never in its way.
  std::unique_ptr<checkout::replication::Shipper> shipper;
  if (cfg.replication) {
    std::string conninfo;
    try {
      conninfo = checkout::replication::resolve_conninfo(*cfg.replication);
    } catch (const std::exception& e) {
      log(Level::error, "replication: no connection string", {{"error", e.what()}});
      return 2;
    }
    shipper = std::make_unique<checkout::replication::Shipper>(
        *cfg.replication, std::move(conninfo), cfg.ledger, [](int level, const std::string& msg, const json& fields) {
          json f = fields;
          f["part"] = "replication";
          log(static_cast<Level>(level), msg, f);
        });
    shipper->start();
  }

  checkout::host::PluginHost host(cfg.plugin_dirs);
  std::vector<std::string> problems;
  for (const auto& m : host.list(&problems))
    log(Level::debug, "plugin found", {{"name", m.name}, {"kind", m.kind}, {"file", m.library.string()}});
  for (const auto& p : problems) log(Level::warning, "bad plugin manifest", {{"error", p}});

  checkout::runner::EventBus bus;
  checkout::runner::LaneOptions lane_options;
  lane_options.stop_grace = cfg.cancel_grace;
  lane_options.log_error = [](const std::string& msg) { log(Level::error, msg, {{"part", "lanes"}}); };
  checkout::runner::LaneManager lanes(*ledger, bus, host, cfg.lanes, cfg.runner, lane_options);
  for (const auto& l : lanes.lanes()) {
    if (l.state == "fault")
      log(Level::error, "lane out of service", {{"lane", l.name}, {"error", l.message}});
    else
      log(Level::info, "lane ready", {{"lane", l.name}});
  }
  try {
    for (const auto& id : lanes.recover_interrupted())
      log(Level::warning, "closed a checkout interrupted by a crash as aborted", {{"checkout", id}});
  } catch (const std::exception& e) {
    // Serving with health 503 beats a crash loop: the operator can see why.
    log(Level::error, "cannot look for checkouts interrupted by a crash", {{"error", e.what()}});
  }

  auto backend = std::make_shared<checkout::app::ApiAdapter>(*ledger, lanes, bus, host, cfg.artifacts_dir,
                                                             CHECKOUT_VERSION);
  backend->set_replication(shipper.get());
  boost::asio::io_context ioc;
  checkout::http::ServerConfig sc;
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(cfg.listen_host, ec);
  if (ec) {
    log(Level::error, "bad listen address", {{"listen", cfg.listen_host}, {"error", ec.message()}});
    return 2;
  }
  sc.endpoint = {address, cfg.listen_port};
  sc.limits = cfg.limits;
  sc.tokens = cfg.tokens;
  sc.web_root = cfg.web_root;
  sc.handler_threads = cfg.handler_threads;
  sc.log = [](checkout::http::LogLevel level, const std::string& msg) {
    log(static_cast<Level>(static_cast<int>(level)), msg, {{"part", "http"}});
  };
  std::unique_ptr<checkout::http::Server> server;
  try {
    server = std::make_unique<checkout::http::Server>(ioc, sc, backend);
    server->start();
  } catch (const std::exception& e) {
    log(Level::error, "cannot serve", {{"error", e.what()}});
    return e.what() == std::string() ? 1 : (dynamic_cast<const std::invalid_argument*>(&e) ? 2 : 1);
  }
  const auto ep = server->local_endpoint();
  const std::string url = "http://" + (ep.address().is_v6() ? "[" + ep.address().to_string() + "]"
                                                             : ep.address().to_string()) +
                          ":" + std::to_string(ep.port()) + "/";
  // The handlers exist before the URL is announced: whoever reads the URL may
  // send SIGTERM at once, and asio queues a signal that comes before run().
  boost::asio::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& e, int sig) {
    if (e) return;
    log(Level::info, "stopping", {{"signal", sig}});
    server->stop();
  });
  log(Level::info, "listening", {{"url", url}, {"tokens", cfg.tokens.size()}});
  std::cout << "checkoutd listening on " << url << std::endl;
  std::vector<std::thread> io;
  for (size_t i = 1; i < cfg.io_threads; ++i) io.emplace_back([&] { ioc.run(); });
  ioc.run();
  for (auto& t : io) t.join();
  // Running checkouts end at their next safe point; the ledger write in flight
  // completes before the lane threads are joined.
  lanes.shutdown();
  server.reset();
  backend->set_replication(nullptr);
  shipper.reset();
  if (lanes.any_abandoned()) {
    // A lane thread is still inside a plugin call: unloading plugins or closing
    // the ledger under it could crash. Every acknowledged write is committed.
    log(Level::warning, "stopped with a hung plugin call abandoned");
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(0);
  }
  log(Level::info, "stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  checkout::app::Invocation inv;
  try {
    inv = checkout::app::parse_command_line(argc, argv);
  } catch (const checkout::app::ConfigError& e) {
    std::cerr << "checkoutd: " << e.what() << std::endl;
    return 2;
  }
  switch (inv.action) {
    case checkout::app::Invocation::Action::help: std::cout << checkout::app::help_text(); return 0;
    case checkout::app::Invocation::Action::version: std::cout << "checkoutd " << CHECKOUT_VERSION << "\n"; return 0;
    case checkout::app::Invocation::Action::run: break;
  }
  if (inv.config.check_only) {
    std::cout << checkout::app::describe(inv.config).dump(2) << std::endl;
    return 0;
  }
  return run(inv.config);
}
