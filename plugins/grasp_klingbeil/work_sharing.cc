#include "work_sharing.h"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <thread>

namespace checkout::grasp_klingbeil {

WorkSharing::WorkSharing(int participants) : active_(participants) {
  if (participants < 1) throw std::logic_error("WorkSharing needs at least one participant");
}

bool WorkSharing::take(Loop& loop, int* index) {
  if (loop.next >= loop.n) return false;
  *index = loop.next++;
  return true;
}

void WorkSharing::run(Loop& loop, int index, std::unique_lock<std::mutex>& lock) {
  lock.unlock();
  std::exception_ptr error;
  try {
    (*loop.job)(index);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  if (error && !loop.error) loop.error = error;
  // The owner may return (and destroy `loop`) once this is counted.
  if (++loop.done == loop.n) changed_.notify_all();
}

void WorkSharing::parallel_for(int n, int threads, const std::function<void(int)>& job) {
  if (n <= 0) return;
  Loop loop;
  loop.n = n;
  loop.job = &job;
  auto work = [&] {
    std::unique_lock<std::mutex> lock(mutex_);
    for (int i; take(loop, &i);) run(loop, i, lock);
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    loops_.push_back(&loop);
  }
  changed_.notify_all();
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return loop.done == loop.n; });
  loops_.erase(std::find(loops_.begin(), loops_.end(), &loop));
  if (loop.error) std::rethrow_exception(loop.error);
}

void WorkSharing::lend_until_all_done() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (active_ <= 0)
    throw std::logic_error("WorkSharing: more lend_until_all_done calls than participants");
  if (--active_ == 0) changed_.notify_all();
  while (true) {
    Loop* open = nullptr;
    int index = 0;
    for (Loop* l : loops_)
      if (take(*l, &index)) {
        open = l;
        break;
      }
    if (open) {
      ++lent_;
      run(*open, index, lock);
      continue;
    }
    if (active_ == 0) return;
    changed_.wait(lock);
  }
}

int WorkSharing::lent_jobs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lent_;
}

}  // namespace checkout::grasp_klingbeil
