#include "plugin_host/worker_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

extern char** environ;

namespace checkout::host {

SharedArena::SharedArena(size_t region_bytes)
    : region_bytes_(region_bytes), size_(region_bytes * kRegions) {
  fd_ = ::memfd_create("checkout-arena", MFD_CLOEXEC);
  if (fd_ < 0)
    throw std::runtime_error(std::string("shared arena: memfd_create failed: ") +
                             std::strerror(errno));
  if (::ftruncate(fd_, static_cast<off_t>(size_)) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::runtime_error(std::string("shared arena: ftruncate failed: ") + std::strerror(e));
  }
  void* p = ::mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (p == MAP_FAILED) {
    const int e = errno;
    ::close(fd_);
    throw std::runtime_error(std::string("shared arena: mmap failed: ") + std::strerror(e));
  }
  base_ = static_cast<char*>(p);
}

SharedArena::~SharedArena() {
  if (base_ != nullptr) ::munmap(base_, size_);
  if (fd_ >= 0) ::close(fd_);
}

std::optional<uint64_t> SharedArena::offset_of(const void* p, size_t n) const {
  const auto a = reinterpret_cast<uintptr_t>(p), b = reinterpret_cast<uintptr_t>(base_);
  if (a < b || a - b > size_ || n > size_ - (a - b)) return std::nullopt;
  return a - b;
}

bool SharedArena::inside(const wire::Region& r, uint64_t offset, uint64_t n) {
  return offset >= r.offset && offset - r.offset <= r.size && n <= r.size - (offset - r.offset);
}

namespace {

// A copy of `fd` numbered above the worker's fixed fds, so that dup2 onto 3 and
// 4 never meets itself (dup2 of an fd onto itself keeps FD_CLOEXEC).
int above_fixed(int fd) {
  const int copy = ::fcntl(fd, F_DUPFD_CLOEXEC, 10);
  if (copy < 0)
    throw WorkerFailure(std::string("cannot duplicate a descriptor: ") + std::strerror(errno));
  return copy;
}

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int s = WTERMSIG(status);
    return "crashed with signal " + std::to_string(s) + " (" + strsignal(s) + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

}  // namespace

WorkerProcess::WorkerProcess(const WorkerSpec& spec, const SharedArena& arena) {
  if (spec.worker.empty() || ::access(spec.worker.c_str(), X_OK) != 0)
    throw WorkerFailure("cannot start the plugin worker: '" + spec.worker +
                        "' is not an executable file");
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0)
    throw WorkerFailure(std::string("socketpair failed: ") + std::strerror(errno));
  int child_sock = -1, child_arena = -1;
  try {
    child_sock = above_fixed(fds[1]);
    child_arena = above_fixed(arena.fd());
  } catch (...) {
    ::close(fds[0]), ::close(fds[1]);
    if (child_sock >= 0) ::close(child_sock);
    throw;
  }
  ::close(fds[1]);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, child_sock, wire::kSocketFd);
  posix_spawn_file_actions_adddup2(&actions, child_arena, wire::kArenaFd);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group: a terminal's Ctrl-C reaches checkoutd alone, which
  // then decides; kill(-pid) also ends whatever the plugin started.
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGPIPE, SIGTERM, SIGINT, SIGHUP, SIGCHLD, SIGUSR1, SIGUSR2, SIGQUIT})
    sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const std::string parent = std::to_string(::getpid());
  char* argv[] = {const_cast<char*>(spec.worker.c_str()), const_cast<char*>(spec.library.c_str()),
                  const_cast<char*>(spec.kind.c_str()), const_cast<char*>(parent.c_str()), nullptr};
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, spec.worker.c_str(), &actions, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(child_sock);
  ::close(child_arena);
  if (rc != 0) {
    ::close(fds[0]);
    throw WorkerFailure("cannot start '" + spec.worker + "': " + std::strerror(rc));
  }
  pid_ = pid;
  fd_ = fds[0];
}

WorkerProcess::~WorkerProcess() {
  if (alive()) reap(true);
  if (fd_ >= 0) ::close(fd_);
}

bool WorkerProcess::alive() const {
  std::lock_guard g(mu_);
  return pid_ > 0;
}

pid_t WorkerProcess::pid() const {
  std::lock_guard g(mu_);
  return pid_;
}

bool WorkerProcess::kill(const std::string& why) {
  std::lock_guard g(mu_);
  if (pid_ <= 0) return false;
  if (killed_why_.empty()) killed_why_ = why;
  ::kill(-pid_, SIGKILL);
  ::kill(pid_, SIGKILL);
  return true;
}

std::string WorkerProcess::reap(bool kill_first) {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  if (kill_first) kill("killed by the host");
  // A worker whose socket closed is dying; give it up to a second before SIGKILL
  // so that its own end (a signal, an exit status) is what gets reported.
  for (int i = 0;; ++i) {
    {
      std::lock_guard g(mu_);
      if (pid_ <= 0) return "ended";
      // Look without reaping first: while the worker is a zombie its pid (and
      // so its process group's id) cannot be reused, so the group kill below
      // reaches only what the plugin started.
      siginfo_t info{};
      const int r = ::waitid(P_PID, static_cast<id_t>(pid_), &info,
                             WEXITED | WNOWAIT | (i < 200 ? WNOHANG : 0));
      if ((r == 0 && info.si_pid == pid_) || (r < 0 && errno == ECHILD)) {
        ::kill(-pid_, SIGKILL);
        int status = 0;
        const bool reaped = ::waitpid(pid_, &status, 0) == pid_;
        pid_ = -1;
        if (!killed_why_.empty()) return killed_why_;
        return reaped ? describe_status(status) : "ended";
      }
      if (i == 199) {
        ::kill(-pid_, SIGKILL);
        ::kill(pid_, SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::vector<char> WorkerProcess::call(wire::Op op, uint64_t seq, const wire::Writer& request,
                                      int timeout_ms) {
  if (!alive()) throw WorkerFailure("is not running");
  std::vector<char> reply;
  if (!wire::send_message(fd_, request.buffer())) throw WorkerFailure(reap(false));
  switch (wire::receive_message(fd_, reply, timeout_ms)) {
    case wire::Received::message:
      break;
    case wire::Received::timeout:
      throw WorkerFailure(discard("did not answer " + std::string(wire::op_name(op)) + " within " +
                                  std::to_string(timeout_ms) + " ms"));
    case wire::Received::eof:
    case wire::Received::error:
      throw WorkerFailure(reap(false));
  }
  wire::Reader r(reply.data(), reply.size());
  const auto h = r.header();
  if (!h || h->magic != wire::kReplyMagic || h->op != static_cast<uint32_t>(op) || h->seq != seq)
    throw WorkerFailure(discard("sent a malformed reply to " + std::string(wire::op_name(op))));
  return reply;
}

std::string WorkerProcess::discard(const std::string& what) {
  {
    std::lock_guard g(mu_);
    if (killed_why_.empty()) killed_why_ = what + "; killed";
  }
  return reap(true);
}

std::string default_worker_path() {
  if (const char* env = std::getenv("CHECKOUT_PLUGIN_WORKER"); env && *env) return env;
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::canonical("/proc/self/exe", ec).parent_path();
  if (ec) return "";
  for (const auto& cand : {dir / "checkout-plugin-worker", dir / "../bin/checkout-plugin-worker",
                           dir / "../libexec/checkoutd/checkout-plugin-worker"}) {
    if (::access(cand.c_str(), X_OK) == 0)
      return std::filesystem::weakly_canonical(cand, ec).string();
  }
  return "";
}

}  // namespace checkout::host
