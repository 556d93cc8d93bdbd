#include "components/planner/worker_pool.hpp"

#include <cstdlib>

namespace nextview::planner {

WorkerPool::WorkerPool(int workers) {
  if (workers < 1) std::abort();  // config validation keeps this from happening
  threads_.reserve(static_cast<std::size_t>(workers - 1));
  for (int i = 1; i < workers; ++i) threads_.emplace_back([this] { WorkerMain(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::RunItems(std::unique_lock<std::mutex>& lock) {
  while (job_ != nullptr && next_item_ < job_size_) {
    const std::size_t item = next_item_++;
    const auto* job = job_;
    lock.unlock();
    (*job)(item);
    lock.lock();
    ++items_done_;
  }
}

void WorkerPool::WorkerMain() {
  std::size_t seen_generation = 0;
  std::unique_lock lock(mutex_);
  while (true) {
    start_.wait(lock, [&] { return stopping_ || generation_ != seen_generation; });
    if (stopping_) return;
    seen_generation = generation_;
    ++busy_threads_;
    RunItems(lock);
    --busy_threads_;
    done_.notify_all();
  }
}

void WorkerPool::ParallelFor(std::size_t n, const std::function<void(std::size_t)>& fn) {
  if (n == 0) return;
  if (threads_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::unique_lock lock(mutex_);
  job_ = &fn;
  job_size_ = n;
  next_item_ = 0;
  items_done_ = 0;
  ++generation_;
  start_.notify_all();
  RunItems(lock);
  // Every item finished and no worker still inside this job (it could otherwise see the
  // next job's fields half-written).
  done_.wait(lock, [&] { return items_done_ == job_size_ && busy_threads_ == 0; });
  job_ = nullptr;
}

}  // namespace nextview::planner
