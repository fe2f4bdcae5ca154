#ifndef CHECKOUT_BARCODE_RETAIL_WORKER_POOL_H_
#define CHECKOUT_BARCODE_RETAIL_WORKER_POOL_H_

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "decoders.h"
#include "raw_read.h"

namespace checkout::barcode_retail {

/// How one decode request ended.
enum class DecodeOutcome { kOk, kCrashed, kTimedOut };

/// Counters of contained worker failures, over the pool's life and per call.
struct CrashCounts {
  int crashes = 0;                   ///< worker died (signal or exit) during a request
  int timeouts = 0;                  ///< worker exceeded the time limit and was killed
  int restarts = 0;                  ///< workers started to replace dead ones
  std::vector<std::string> details;  ///< e.g. "zxing: signal 6 (Aborted)"
};

/// One checkout-barcode-worker process, talking over a socketpair.
class WorkerProcess {
 public:
  /// Starts the worker binary at `path` with posix_spawn.
  /// @throws std::runtime_error if it cannot be started.
  explicit WorkerProcess(const std::string& path);
  ~WorkerProcess();
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  /// Sends `image` to `decoder` and waits up to `timeout_ms` for the reply.
  /// On kCrashed / kTimedOut the process is gone (reaped) and `detail` says why;
  /// the object must then be replaced.
  DecodeOutcome decode(Decoder decoder, bool aligned, int zbar_density, const GrayView& image,
                       int timeout_ms, RawReads& out, std::string& detail);

 private:
  std::string reap(bool kill_first);
  pid_t pid_ = -1;
  int fd_ = -1;
};

/// One decode job of a batch: an image view and a decoder.
struct DecodeJob {
  GrayView image;
  Decoder decoder = Decoder::kZxing;
  bool aligned = false;  ///< bars already upright in `image`
  RawReads reads;        ///< filled by run()
  DecodeOutcome outcome = DecodeOutcome::kOk;
  int zbar_density = 1;  ///< zbar scans every n-th line
};

/// A fixed set of worker processes, one per thread, restarted when they die.
class WorkerPool {
 public:
  /// @throws std::runtime_error if `worker_path` cannot be started.
  /// @pre threads >= 1.
  WorkerPool(std::string worker_path, int threads, int timeout_ms);

  /// Runs every job, spreading them over the workers (threads in parallel).
  /// Never throws for a decoder failure: crashes and timeouts are recorded in
  /// the job and in `counts`.
  void run(std::vector<DecodeJob>& jobs, CrashCounts& counts);

  int threads() const { return static_cast<int>(workers_.size()); }

 private:
  std::string path_;
  int timeout_ms_;
  std::vector<std::unique_ptr<WorkerProcess>> workers_;
};

/// Finds checkout-barcode-worker beside the binary or shared object that holds
/// this code (dladdr): same folder, ../bin, ../libexec. Returns "" if none.
std::string default_worker_path();

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_WORKER_POOL_H_
