// Loops of independent jobs that threads with nothing left of their own help
// with: the planner's two views run at once, and the one done first lends its
// thread to the other's angle search and sampling (issue 15).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_WORK_SHARING_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_WORK_SHARING_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <vector>

namespace checkout::grasp_klingbeil {

/// Shared by `participants` threads, each running its own work and calling
/// parallel_for for its loops; a participant that has finished calls
/// lend_until_all_done() and runs jobs of the others' loops until every
/// participant has finished. Which thread runs a job never changes its result
/// (jobs write to their own slots), so results do not depend on the sharing.
class WorkSharing {
 public:
  /// @pre participants >= 1.
  explicit WorkSharing(int participants = 1);
  WorkSharing(const WorkSharing&) = delete;
  WorkSharing& operator=(const WorkSharing&) = delete;

  /// Runs job(i) for every i in [0, n) on the caller's thread, threads - 1 new
  /// ones, and any participant lending itself meanwhile; returns when all are
  /// done. @throws the first exception a job threw (after all jobs ended).
  void parallel_for(int n, int threads, const std::function<void(int)>& job);

  /// Marks the caller's own work done, then runs jobs of the other
  /// participants' loops until all of them have called this.
  /// @pre called once per participant.
  void lend_until_all_done();

  /// Jobs run by lending participants so far (for the plan's report).
  int lent_jobs() const;

 private:
  struct Loop {
    int n = 0;
    int next = 0;  // guarded by mutex_
    int done = 0;  // guarded by mutex_
    const std::function<void(int)>* job = nullptr;
    std::exception_ptr error;
  };
  // Takes the next index of `loop` (mutex_ held); false when all are taken.
  static bool take(Loop& loop, int* index);
  // Runs job `index` of `loop` with mutex_ released, then counts it done.
  void run(Loop& loop, int index, std::unique_lock<std::mutex>& lock);

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Loop*> loops_;  // loops with jobs possibly left
  int active_;                // participants still on their own work
  int lent_ = 0;              // jobs run in lend_until_all_done
};

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_WORK_SHARING_H_
