#pragma once

// Runs a real Server on a loopback port with a FakeApiBackend, on two I/O threads.

#include <cstdio>
#include <cstdlib>
#include <future>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "http/server.h"
#include "server/http/fake_api_backend.h"
#include "server/http/test_client.h"

namespace checkout::http::testing {

inline const std::string kPosToken = "pos-token-0123456789";
inline const std::string kOperatorToken = "operator-token-0123456789";
inline const std::string kReadToken = "read-token-0123456789";

inline ServerConfig test_config() {
  ServerConfig cfg;
  cfg.endpoint = {asio::ip::make_address("127.0.0.1"), 0};
  cfg.tokens = {{"pos-1", kPosToken, Role::pos},
                {"operator-1", kOperatorToken, Role::operator_role},
                {"reader-1", kReadToken, Role::read_only}};
  cfg.limits.idle_timeout = std::chrono::seconds(5);
  cfg.limits.shutdown_grace = std::chrono::seconds(2);
  // HTTP_TEST_LOG=1 shows the server's log lines while debugging a test.
  cfg.log = [](LogLevel, const std::string& line) {
    if (std::getenv("HTTP_TEST_LOG")) std::fprintf(stderr, "server: %s\n", line.c_str());
  };
  return cfg;
}

class ServerFixture {
 public:
  explicit ServerFixture(ServerConfig cfg = test_config(),
                         std::shared_ptr<FakeApiBackend> backend = std::make_shared<FakeApiBackend>())
      : backend(std::move(backend)) {
    server = std::make_unique<Server>(ioc, std::move(cfg), this->backend);
    server->start();
    endpoint = server->local_endpoint();
    for (int i = 0; i < 2; ++i) {
      runners.push_back(std::async(std::launch::async, [this] { ioc.run(); }));
    }
  }

  ~ServerFixture() { stop(); }

  /// Graceful stop; true when the io_context ran out of work in time (every
  /// connection closed, nothing left behind).
  bool stop() {
    if (stopped) return stopped_cleanly;
    stopped = true;
    server->stop();
    stopped_cleanly = true;
    for (auto& r : runners) {
      if (r.wait_for(std::chrono::seconds(15)) != std::future_status::ready) {
        stopped_cleanly = false;
        ioc.stop();
      }
    }
    for (auto& r : runners) r.wait();
    server.reset();
    return stopped_cleanly;
  }

  Client client() { return Client(endpoint); }

  asio::io_context ioc;
  std::shared_ptr<FakeApiBackend> backend;
  std::unique_ptr<Server> server;
  tcp::endpoint endpoint;
  std::vector<std::future<void>> runners;
  bool stopped = false;
  bool stopped_cleanly = false;
};

}  // namespace checkout::http::testing
