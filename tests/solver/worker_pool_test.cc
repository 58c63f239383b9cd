#include "solver/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace hapfem {
namespace {

struct Counts {
  std::vector<std::atomic<int>> runs = std::vector<std::atomic<int>>(37);
  std::vector<std::thread::id> thread_of = std::vector<std::thread::id>(37);
};

void CountTask(void* context, int task) {
  auto* counts = static_cast<Counts*>(context);
  counts->runs[task].fetch_add(1);
  counts->thread_of[task] = std::this_thread::get_id();
}

TEST(WorkerPoolTest, EveryTaskRunsOncePerBatchOnThreadIModN) {
  for (int threads : {1, 2, 3}) {
    for (bool pin : {false, true}) {
      WorkerPool pool(threads, pin);
      EXPECT_EQ(pool.threads(), threads);
      if (threads == 1) {
        EXPECT_FALSE(pool.pinned());
      }
      Counts counts;
      for (int batch = 0; batch < 200; ++batch) pool.Run(37, &CountTask, &counts);
      for (int task = 0; task < 37; ++task) {
        EXPECT_EQ(counts.runs[task].load(), 200) << threads << " threads, task " << task;
        // Task i and task i + N ran on the same thread.
        if (task >= threads) {
          EXPECT_EQ(counts.thread_of[task], counts.thread_of[task - threads]);
        }
      }
      // The caller runs its own share: task 0.
      EXPECT_EQ(counts.thread_of[0], std::this_thread::get_id());
    }
  }
}

}  // namespace
}  // namespace hapfem
