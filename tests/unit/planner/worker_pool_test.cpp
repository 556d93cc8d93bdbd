// The planner's worker pool: every item exactly once, any worker count, reusable.
#include "components/planner/worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace nextview::planner {
namespace {

TEST(WorkerPoolTest, RunsEveryItemExactlyOnceForAnyWorkerCount) {
  for (int workers : {1, 2, 3, 8}) {
    WorkerPool pool(workers);
    EXPECT_EQ(pool.workers(), workers);
    for (std::size_t n : {0u, 1u, 2u, 7u, 100u}) {
      std::vector<std::atomic<int>> hits(n);
      pool.ParallelFor(n, [&](std::size_t i) { hits[i].fetch_add(1); });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << workers << " workers, item " << i;
    }
  }
}

TEST(WorkerPoolTest, ManyShortJobsInARow) {
  WorkerPool pool(4);
  std::atomic<long> sum{0};
  for (int job = 0; job < 2000; ++job) pool.ParallelFor(3, [&](std::size_t i) { sum += static_cast<long>(i); });
  EXPECT_EQ(sum.load(), 2000L * 3);
}

}  // namespace
}  // namespace nextview::planner
