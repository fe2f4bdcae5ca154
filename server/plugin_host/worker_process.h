// One checkout-plugin-worker child: spawned with a socketpair and the lane's
// shared arena, called with a deadline per request, killed and reaped with the
// cause named when it crashes, hangs or is interrupted.
#ifndef CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROCESS_H_
#define CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROCESS_H_

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugin_host/worker_protocol.h"

namespace checkout::host {

/// A memfd both the host and its workers map (MAP_SHARED): frames and images
/// pass between them without crossing the socket. Pages are only allocated as
/// they are written, so the size is an upper bound, not a cost.
class SharedArena {
 public:
  /// Default: four regions of 32 MB (driver frame, driver image, planner input,
  /// reader input); a 640x480 frame with colour takes 4.9 MB.
  static constexpr size_t kRegionBytes = size_t{32} << 20;
  static constexpr int kRegions = 4;
  enum RegionIndex { kDriverFrame = 0, kDriverImage = 1, kPlannerInput = 2, kReaderInput = 3 };

  /// @throws std::runtime_error when memfd_create, ftruncate or mmap fail.
  explicit SharedArena(size_t region_bytes = kRegionBytes);
  ~SharedArena();
  SharedArena(const SharedArena&) = delete;
  SharedArena& operator=(const SharedArena&) = delete;

  int fd() const { return fd_; }
  size_t size() const { return size_; }
  char* base() const { return base_; }
  wire::Region region(RegionIndex i) const { return {i * region_bytes_, region_bytes_}; }
  /// The offset of [p, p + n) when it lies wholly inside the arena.
  std::optional<uint64_t> offset_of(const void* p, size_t n) const;
  /// True when [offset, offset + n) lies inside `r` (overflow-safe).
  static bool inside(const wire::Region& r, uint64_t offset, uint64_t n);

 private:
  int fd_ = -1;
  size_t region_bytes_;
  size_t size_;
  char* base_ = nullptr;
};

/// A worker died, hung, answered garbage or was interrupted; what() is the
/// cause without the plugin's name ("crashed with signal 11 (Segmentation
/// fault)", "did not answer plan within 5000 ms"). The process is gone.
class WorkerFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What to start: `worker` LIBRARY KIND.
struct WorkerSpec {
  std::string worker;   ///< path of checkout-plugin-worker
  std::string library;  ///< absolute path of the plugin .so
  std::string kind;     ///< "robot_driver" | "grasp_planner" | "barcode_reader"
};

/// One child process. call() is for one thread; kill() may come from any thread.
class WorkerProcess {
 public:
  /// Starts the worker in its own process group, stdin /dev/null, only fds 0-4
  /// (3 = socket, 4 = arena), default signal dispositions, an empty signal mask.
  /// @throws WorkerFailure when it cannot be started.
  WorkerProcess(const WorkerSpec& spec, const SharedArena& arena);
  /// Kills the process group and reaps the worker.
  ~WorkerProcess();
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  /// Sends `request` and waits up to `timeout_ms` for its reply (a message with
  /// the reply magic, the same op and seq). `request` must have been built with
  /// next_seq().
  /// @throws WorkerFailure (the process then killed and reaped) on EOF, timeout,
  ///   an interrupt or a malformed reply.
  std::vector<char> call(wire::Op op, uint64_t seq, const wire::Writer& request, int timeout_ms);
  /// Kills and reaps after a reply that failed the caller's validation.
  /// @returns the cause to report, e.g. "answered garbage (...); killed".
  std::string discard(const std::string& what);
  uint64_t next_seq() { return ++seq_; }
  /// Kills the worker (SIGKILL to its group) so that a call in progress fails
  /// with `why`. Thread-safe; false when already gone.
  bool kill(const std::string& why);
  bool alive() const;
  pid_t pid() const;

 private:
  // Waits (briefly, then with SIGKILL) for the process and describes its end.
  std::string reap(bool kill_first);
  mutable std::mutex mu_;  // pid_ and killed_why_, against kill() from other threads
  pid_t pid_ = -1;
  std::string killed_why_;
  int fd_ = -1;
  uint64_t seq_ = 0;
};

/// checkout-plugin-worker beside this executable (same folder, ../bin,
/// ../libexec/checkoutd), or $CHECKOUT_PLUGIN_WORKER when set. "" if none.
std::string default_worker_path();

}  // namespace checkout::host

#endif  // CHECKOUT_SERVER_PLUGIN_HOST_WORKER_PROCESS_H_
