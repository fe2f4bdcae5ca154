#pragma once

// Starts build/bin/checkoutd as a child process on a free loopback port, with a
// config written into a fresh folder, and stops or kills it.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <filesystem>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <nlohmann/json.hpp>

extern char** environ;

namespace checkout::integration {

namespace fs = std::filesystem;

/// A fresh folder under the system temp dir, removed at the end.
struct TempDir {
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "checkoutd-it-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

inline const char* kPosToken = "it-pos-token-0123456789";
inline const char* kOperatorToken = "it-operator-token-0123456789";
inline const char* kReadToken = "it-read-token-0123456789";

/// A config running fake plugins on one lane, ledger and artifacts in `dir`.
inline nlohmann::json fake_config(const fs::path& dir) {
  const nlohmann::json catalogue = nlohmann::json::array({
      {{"gtin", "05012345678900"}, {"name", "Tea 80 bags"}, {"price_cents", 349}},
      {{"gtin", "04006381333931"}, {"name", "Pencil"}, {"price_cents", 99}},
      {{"gtin", "08712345678906"}, {"name", "Oat milk 1 l"}, {"price_cents", 215}},
  });
  std::ofstream(dir / "catalogue.json") << catalogue.dump(2);
  return {
      {"ledger", (dir / "ledger.db").string()},
      {"catalogue", (dir / "catalogue.json").string()},
      {"artifacts_dir", (dir / "artifacts").string()},
      {"web_root", std::string(CHECKOUT_SOURCE_DIR) + "/web"},
      {"plugin_dirs", {CHECKOUT_FAKE_PLUGIN_DIR}},
      {"plugins",
       {{"robot_driver", {{"name", "fake_robot"}, {"config", {{"delay_ms", 0}}}}},
        {"grasp_planner", {{"name", "fake_planner"}, {"config", nlohmann::json::object()}}},
        {"barcode_reader", {{"name", "fake_reader"}, {"config", nlohmann::json::object()}}}}},
      {"lanes", {{{"name", "lane-1"}}, {{"name", "lane-2"}}}},
      {"tokens",
       {{{"name", "pos-1"}, {"role", "pos"}, {"secret", kPosToken}},
        {{"name", "operator-1"}, {"role", "operator"}, {"secret", kOperatorToken}},
        {{"name", "reader-1"}, {"role", "read-only"}, {"secret", kReadToken}}}},
      {"limits", {{"body_bytes", 16384}, {"header_bytes", 4096}}},
      {"runner", {{"max_regrasps", 1}, {"wrist_step_deg", 90}, {"flip", false}}},
      {"log_level", "info"},
  };
}

/// The checkoutd under test: build/bin/checkoutd, or $CHECKOUTD_BINARY (to run
/// these tests against another build, e.g. to see a regression test fail).
inline std::string checkoutd_binary() {
  const char* other = std::getenv("CHECKOUTD_BINARY");
  return other && *other ? other : std::string(CHECKOUT_BINARY_DIR) + "/bin/checkoutd";
}

/// One checkoutd process.
class CheckoutdProcess {
 public:
  /// Writes `config` to dir/checkoutd.json and starts the server (`binary`,
  /// default checkoutd_binary()) on 127.0.0.1:0; returns once it printed its URL.
  /// `wrapper` runs before the binary (e.g. {"/bin/sh", "-c", "ulimit -f 0; exec \"$0\" \"$@\""}).
  /// @throws std::runtime_error if it exits or stays silent for 60 s.
  CheckoutdProcess(const fs::path& dir, const nlohmann::json& config, std::vector<std::string> wrapper = {},
                   const std::string& binary = checkoutd_binary())
      : dir_(dir) {
    const fs::path cfg = dir / "checkoutd.json";
    std::ofstream(cfg) << config.dump(2);
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    const std::string log = (dir / "checkoutd.log").string();
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    std::vector<std::string> args = wrapper;
    for (const std::string& a : {binary, std::string("--config"), cfg.string(), std::string("--listen"),
                                std::string("127.0.0.1:0")})
      args.push_back(a);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, args[0].c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(out[1]);
    if (rc != 0) {
      ::close(out[0]);
      throw std::runtime_error("cannot start " + binary + ": " + std::strerror(rc));
    }
    out_fd_ = out[0];
    const std::regex url(R"(listening on http://127\.0\.0\.1:(\d+)/)");
    std::string seen;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_fd_, POLLIN, 0};
      if (::poll(&p, 1, 200) > 0) {
        char buf[512];
        const ssize_t n = ::read(out_fd_, buf, sizeof buf);
        if (n <= 0) break;
        seen.append(buf, static_cast<std::size_t>(n));
        std::smatch m;
        if (std::regex_search(seen, m, url)) {
          endpoint = {boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(std::stoi(m[1]))};
          return;
        }
      }
    }
    kill(SIGKILL);
    throw std::runtime_error("checkoutd did not start; stdout: " + seen + "\nlog: " + log_text());
  }

  ~CheckoutdProcess() {
    if (pid_ > 0) {
      stop();
    }
    if (out_fd_ >= 0) ::close(out_fd_);
  }

  /// SIGTERM, then waits (SIGKILL after 20 s); returns the exit status
  /// (128 + signal when killed by one).
  int stop() {
    if (pid_ <= 0) return exit_status_;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      if (reap(false)) return exit_status_;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(SIGKILL);
    return exit_status_;
  }

  /// Sends `sig` and, for SIGKILL, waits for the process to go.
  void kill(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    if (sig == SIGKILL) reap(true);
  }

  /// Waits up to `seconds` for the process to exit by itself; its exit status
  /// (as stop()), or -1 if it is still running.
  int wait_exit(int seconds) {
    for (int i = 0; i < seconds * 10; ++i) {
      if (reap(false) || pid_ <= 0) return exit_status_;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return -1;
  }

  std::string log_text() const {
    std::ifstream in(dir_ / "checkoutd.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  /// The server's pid while it runs, else -1.
  pid_t pid() const { return pid_; }

  boost::asio::ip::tcp::endpoint endpoint;

 private:
  bool reap(bool block) {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
    if (r != pid_) return false;
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
    return true;
  }

  fs::path dir_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int exit_status_ = -1;
};

}  // namespace checkout::integration
