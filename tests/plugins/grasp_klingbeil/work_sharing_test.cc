#include "work_sharing.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace checkout::grasp_klingbeil {
namespace {

TEST(WorkSharing, RunsEveryJobOnceOnAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    WorkSharing sharing;
    std::vector<std::atomic<int>> runs(37);
    sharing.parallel_for(37, threads, [&](int i) { ++runs[i]; });
    for (int i = 0; i < 37; ++i)
      EXPECT_EQ(runs[i].load(), 1) << "job " << i << ", threads " << threads;
  }
}

TEST(WorkSharing, NoJobsReturnsAtOnce) {
  WorkSharing sharing;
  bool ran = false;
  sharing.parallel_for(0, 2, [&](int) { ran = true; });
  EXPECT_FALSE(ran);
}

// Whichever thread takes job 0 waits until job 1 is done: with one thread of
// its own, the loop can only finish if the lending participant runs job 1.
TEST(WorkSharing, AParticipantDoneFirstRunsTheOthersJobs) {
  WorkSharing sharing(2);
  std::mutex m;
  std::condition_variable cv;
  bool one_done = false;
  std::thread::id ran_on[2];
  bool timed_out = false;
  std::thread lender([&] { sharing.lend_until_all_done(); });
  sharing.parallel_for(2, 1, [&](int i) {
    std::unique_lock<std::mutex> lock(m);
    ran_on[i] = std::this_thread::get_id();
    if (i == 1) {
      one_done = true;
      cv.notify_all();
    } else {
      timed_out = !cv.wait_for(lock, std::chrono::seconds(20), [&] { return one_done; });
    }
  });
  sharing.lend_until_all_done();
  lender.join();
  EXPECT_FALSE(timed_out);
  EXPECT_NE(ran_on[0], ran_on[1]);
  EXPECT_EQ(sharing.lent_jobs(), 1);
}

TEST(WorkSharing, AJobsExceptionReachesTheOwnerAfterAllJobs) {
  WorkSharing sharing(2);
  std::thread lender([&] { sharing.lend_until_all_done(); });
  std::atomic<int> runs{0};
  EXPECT_THROW(sharing.parallel_for(16, 1,
                                    [&](int i) {
                                      ++runs;
                                      if (i == 3) throw std::runtime_error("job 3");
                                    }),
               std::runtime_error);
  EXPECT_EQ(runs.load(), 16);
  sharing.lend_until_all_done();
  lender.join();
}

TEST(WorkSharing, MoreLendersThanParticipantsIsABug) {
  EXPECT_THROW(WorkSharing(0), std::logic_error);
  WorkSharing sharing(1);
  sharing.lend_until_all_done();
  EXPECT_THROW(sharing.lend_until_all_done(), std::logic_error);
}

}  // namespace
}  // namespace checkout::grasp_klingbeil
