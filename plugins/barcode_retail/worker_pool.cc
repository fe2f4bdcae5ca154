#include "worker_pool.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "worker_protocol.h"

extern char** environ;

namespace checkout::barcode_retail {

WorkerProcess::WorkerProcess(const std::string& path) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0)
    throw std::runtime_error(std::string("barcode worker: socketpair failed: ") +
                             std::strerror(errno));
  // fd 3 in the child is the worker's end; dup2 clears CLOEXEC on the copy.
  int child_end = fds[1];
  if (child_end == 3) {
    child_end = ::fcntl(fds[1], F_DUPFD_CLOEXEC, 4);
    ::close(fds[1]);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, child_end, 3);
  char* argv[] = {const_cast<char*>(path.c_str()), nullptr};
  const int rc = ::posix_spawn(&pid_, path.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(child_end);
  if (rc != 0) {
    ::close(fds[0]);
    throw std::runtime_error("barcode worker: cannot start '" + path + "': " + std::strerror(rc));
  }
  fd_ = fds[0];
}

WorkerProcess::~WorkerProcess() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    // Closing the socket ends the worker's loop; wait briefly, then make sure.
    int status = 0;
    for (int i = 0; i < 50 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) ::usleep(1000);
    if (::waitpid(pid_, &status, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
    }
  }
}

std::string WorkerProcess::reap(bool kill_first) {
  if (fd_ >= 0) ::close(fd_), fd_ = -1;
  if (pid_ <= 0) return "no process";
  if (kill_first) ::kill(pid_, SIGKILL);
  int status = 0;
  pid_t r;
  do r = ::waitpid(pid_, &status, 0);
  while (r < 0 && errno == EINTR);
  pid_ = -1;
  if (WIFSIGNALED(status))
    return "signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

DecodeOutcome WorkerProcess::decode(Decoder decoder, bool aligned, int zbar_density,
                                    const GrayView& image, int timeout_ms, RawReads& out,
                                    std::string& detail) {
  out.clear();
  if (send_request(fd_, decoder, aligned, image, zbar_density)) {
    if (auto reply = receive_reply(fd_, timeout_ms)) {
      out = std::move(*reply);
      return DecodeOutcome::kOk;
    }
  }
  // Either EOF (the worker died) or silence past the deadline: tell them apart
  // by whether the process is still there.
  int status = 0;
  const bool alive = ::waitpid(pid_, &status, WNOHANG) == 0;
  if (!alive) {
    ::close(fd_), fd_ = -1;
    pid_ = -1;
    detail = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) + " (" +
                                       strsignal(WTERMSIG(status)) + ")"
                                 : "exit " + std::to_string(WEXITSTATUS(status));
    return DecodeOutcome::kCrashed;
  }
  // Alive but the socket failed or timed out; give a dying worker a moment. Its
  // socket closes before it can be reaped, and a crash's exit (a core dump) can
  // take longer than 20 ms on a loaded machine: 20 ms once made a SIGFPE a
  // timeout under ctest -j2 at load 8-10 (BarcodeRetailWorkerCrash). Up to 0.5 s.
  bool reaped = false;
  for (int i = 0; i < 50 && !reaped; ++i) {
    ::usleep(10000);
    reaped = ::waitpid(pid_, &status, WNOHANG) == pid_;
  }
  if (reaped) {
    ::close(fd_), fd_ = -1;
    pid_ = -1;
    detail = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) + " (" +
                                       strsignal(WTERMSIG(status)) + ")"
                                 : "exit " + std::to_string(WEXITSTATUS(status));
    return DecodeOutcome::kCrashed;
  }
  detail = "timeout after " + std::to_string(timeout_ms) + " ms, killed: " + reap(true);
  return DecodeOutcome::kTimedOut;
}

WorkerPool::WorkerPool(std::string worker_path, int threads, int timeout_ms)
    : path_(std::move(worker_path)), timeout_ms_(timeout_ms) {
  if (threads < 1) throw std::invalid_argument("barcode worker pool: threads must be >= 1");
  if (path_.empty() || ::access(path_.c_str(), X_OK) != 0)
    throw std::runtime_error("barcode worker: '" + path_ + "' is not an executable file");
  for (int i = 0; i < threads; ++i) workers_.push_back(std::make_unique<WorkerProcess>(path_));
}

void WorkerPool::run(std::vector<DecodeJob>& jobs, CrashCounts& counts) {
  std::atomic<size_t> next{0};
  std::mutex mu;
  auto loop = [&](size_t w) {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      DecodeJob& job = jobs[i];
      std::string detail;
      job.outcome = workers_[w]->decode(job.decoder, job.aligned, job.zbar_density, job.image,
                                        timeout_ms_, job.reads, detail);
      if (job.outcome == DecodeOutcome::kOk) continue;
      std::lock_guard lock(mu);
      (job.outcome == DecodeOutcome::kCrashed ? counts.crashes : counts.timeouts)++;
      counts.details.push_back(std::string(decoder_name(job.decoder)) + ": " + detail);
      try {
        workers_[w] = std::make_unique<WorkerProcess>(path_);
        counts.restarts++;
      } catch (const std::exception& e) {
        counts.details.push_back(std::string("restart failed: ") + e.what());
        workers_[w].reset();
        return;  // the remaining workers carry on
      }
    }
  };
  std::vector<std::thread> extra;
  for (size_t w = 1; w < workers_.size(); ++w)
    if (workers_[w]) extra.emplace_back(loop, w);
  if (workers_[0]) loop(0);
  for (auto& t : extra) t.join();
  // A worker that could not be restarted is retried on the next call.
  for (auto& w : workers_)
    if (!w) {
      try {
        w = std::make_unique<WorkerProcess>(path_);
        counts.restarts++;
      } catch (const std::exception&) {
      }
    }
  bool any = false;
  for (auto& w : workers_) any = any || w;
  if (!any)
    throw std::runtime_error("barcode worker: no worker process could be started from '" + path_ +
                             "'");
}

std::string default_worker_path() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&default_worker_path), &info) == 0 || !info.dli_fname)
    return "";
  std::error_code ec;
  std::filesystem::path self = std::filesystem::canonical("/proc/self/exe", ec);
  std::filesystem::path here = std::filesystem::canonical(info.dli_fname, ec);
  if (ec) here = self;
  const std::filesystem::path dir = here.parent_path();
  for (const auto& cand : {dir / "checkout-barcode-worker", dir / "../bin/checkout-barcode-worker",
                           dir / "../libexec/checkout-barcode-worker"}) {
    if (::access(cand.c_str(), X_OK) == 0)
      return std::filesystem::weakly_canonical(cand, ec).string();
  }
  return "";
}

}  // namespace checkout::barcode_retail
