#pragma once
/// @file
/// A fixed pool of worker threads for the planner's parallel-for over candidates.

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace nextview::planner {

/// `workers` threads in all: workers - 1 owned threads plus the thread that calls
/// ParallelFor, which takes items too. Items are handed out by an atomic counter, so which
/// thread runs which item varies; callers make each item's result depend only on its index
/// (that is what keeps a plan identical for any worker count).
///
/// Thread-safety: ParallelFor is called from one thread at a time.
class WorkerPool {
 public:
  /// @pre workers >= 1.
  explicit WorkerPool(int workers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs fn(i) for every i in [0, n), returns when all have finished. `fn` must not throw
  /// (the planner catches per candidate); an escaping exception terminates (a bug).
  void ParallelFor(std::size_t n, const std::function<void(std::size_t)>& fn);

  [[nodiscard]] int workers() const { return static_cast<int>(threads_.size()) + 1; }

 private:
  void WorkerMain();
  void RunItems(std::unique_lock<std::mutex>& lock);

  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  std::vector<std::thread> threads_;
  // Guarded by mutex_:
  const std::function<void(std::size_t)>* job_{nullptr};
  std::size_t job_size_{0};
  std::size_t next_item_{0};
  std::size_t items_done_{0};
  std::size_t generation_{0};
  int busy_threads_{0};
  bool stopping_{false};
};

}  // namespace nextview::planner
