#pragma once

// A throw-away PostgreSQL server from Debian's packages for tests and benchmarks:
// initdb into a fresh folder, postgres on a free loopback port, stopped (and the
// folder removed) at the end. PostgreSQL refuses to run as root, so as root the
// server runs as `nobody`. Tests skip when the binaries are not installed.

#include <fcntl.h>
#include <grp.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <libpq-fe.h>

namespace checkout::replication::testing {

namespace fs = std::filesystem;

/// The folder of Debian's initdb and postgres (newest version), or nullopt.
inline std::optional<fs::path> postgres_bin_dir() {
  std::error_code ec;
  std::optional<fs::path> best;
  if (!fs::is_directory("/usr/lib/postgresql", ec)) return best;
  for (const auto& d : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const fs::path bin = d.path() / "bin";
    if (fs::exists(bin / "initdb") && fs::exists(bin / "postgres") && (!best || bin > *best))
      best = bin;
  }
  return best;
}

inline const char* kNoPostgres =
    "PostgreSQL server binaries not found under /usr/lib/postgresql/*/bin (Debian package "
    "postgresql; deploy/install-deps.sh installs it): skipping";

class TempPostgres {
 public:
  /// Creates the cluster and starts the server. `durable`: fsync on, as in
  /// production (benchmarks); off makes tests faster. @throws std::runtime_error.
  /// @pre postgres_bin_dir() has a value.
  explicit TempPostgres(bool durable = false) : bin_(*postgres_bin_dir()), durable_(durable) {
    std::string tmpl = (fs::temp_directory_path() / "checkout-pg-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    root_ = tmpl;
    data_ = root_ / "data";
    fs::create_directory(data_);
    if (::geteuid() == 0) {
      const passwd* pw = ::getpwnam("nobody");
      if (!pw)
        throw std::runtime_error(
            "running as root and there is no user 'nobody' to run postgres as");
      uid_ = pw->pw_uid;
      gid_ = pw->pw_gid;
      for (const fs::path& p : {root_, data_})
        if (::chown(p.c_str(), *uid_, *gid_) != 0)
          throw std::runtime_error("chown " + p.string() + " failed");
    }
    ::chmod(root_.c_str(), 0755);
    ::chmod(data_.c_str(), 0700);
    port_ = free_port();
    const int rc = run_as({(bin_ / "initdb").string(), "-D", data_.string(), "-U", "checkout", "-A",
                           "trust", "-E", "UTF8", "--no-sync", "--locale=C"},
                          root_ / "initdb.log");
    if (rc != 0)
      throw std::runtime_error("initdb failed (" + std::to_string(rc) +
                               "): " + log_text("initdb.log"));
    start();
  }

  ~TempPostgres() {
    stop();
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  /// Starts the server (again) on the same port and data. Blocks until it accepts.
  void start() {
    if (pid_ > 0) return;
    pid_ = run_as_async({(bin_ / "postgres").string(), "-D", data_.string(), "-p",
                         std::to_string(port_), "-k", root_.string(), "-c",
                         "listen_addresses=127.0.0.1", "-c", durable_ ? "fsync=on" : "fsync=off",
                         "-c", "max_connections=50", "-c", "shared_buffers=32MB"},
                        root_ / "postgres.log");
    const std::string ping = conninfo("postgres");
    for (int i = 0; i < 300; ++i) {
      if (PQping(ping.c_str()) == PQPING_OK) return;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("postgres exited: " + log_text("postgres.log"));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    throw std::runtime_error("postgres did not accept connections in 15 s: " +
                             log_text("postgres.log"));
  }

  /// Fast shutdown (SIGINT): open connections are cut, as when head office goes down.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGINT);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  bool running() const { return pid_ > 0; }
  int port() const { return port_; }
  /// key=value connection string for `dbname` as the cluster's superuser.
  std::string conninfo(const std::string& dbname = "postgres") const {
    return "host=127.0.0.1 port=" + std::to_string(port_) + " user=checkout dbname=" + dbname;
  }
  std::string log_text(const std::string& name) const {
    std::ifstream in(root_ / name);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  const fs::path& root() const { return root_; }

 private:
  static int free_port() {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      ::close(s);
      throw std::runtime_error("cannot find a free port");
    }
    ::close(s);
    return ntohs(a.sin_port);
  }

  // Everything the child needs is made before fork(): after it, in a process with
  // threads, only async-signal-safe calls are allowed until exec.
  pid_t run_as_async(const std::vector<std::string>& argv, const fs::path& log) const {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const std::string log_s = log.string();
    const std::string dir_s = root_.string();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      const int fd = ::open(log_s.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      // Its own folder as working directory: `nobody` may not enter the caller's.
      if (::chdir(dir_s.c_str()) != 0) ::_exit(125);
      if (uid_) {
        if (fd >= 0) (void)::fchown(fd, *uid_, *gid_);
        if (::setgroups(0, nullptr) != 0 || ::setgid(*gid_) != 0 || ::setuid(*uid_) != 0)
          ::_exit(126);
      }
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    return pid;
  }

  int run_as(const std::vector<std::string>& argv, const fs::path& log) const {
    const pid_t pid = run_as_async(argv, log);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  fs::path bin_, root_, data_;
  std::optional<uid_t> uid_;
  std::optional<gid_t> gid_;
  bool durable_ = false;
  int port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace checkout::replication::testing
