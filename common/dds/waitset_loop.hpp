#pragma once
/// @file
/// The thread a component owns: waits on a Fast DDS WaitSet for its readers' data and for
/// its timers, and runs the handlers there, one at a time, so component state needs no locks.

#include "common/dds/endpoint.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <vector>

namespace nextview::dds {

class WaitSetLoop {
 public:
  using Clock = std::chrono::steady_clock;

  WaitSetLoop();
  ~WaitSetLoop();
  WaitSetLoop(const WaitSetLoop&) = delete;
  WaitSetLoop& operator=(const WaitSetLoop&) = delete;

  /// Calls `on_data` on the loop thread whenever `reader` has data. `on_data` should take
  /// everything available (Reader::TakeAll). Add before Run(); the reader must outlive the loop.
  void OnData(ReaderBase& reader, std::function<void()> on_data);
  /// Calls `tick` every `period` on the loop thread, the first time one period after Run().
  void Every(Clock::duration period, std::function<void()> tick);

  /// Runs handlers until Stop(). Exceptions from a handler propagate out of Run().
  void Run();
  /// Makes Run() return after the handler in progress, if any. Thread- and signal-safe enough
  /// to call from any thread.
  void Stop();
  bool stopping() const { return stop_.load(); }

 private:
  struct Timer {
    Clock::duration period;
    Clock::time_point next;
    std::function<void()> tick;
  };
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::GuardCondition wake_;
  std::vector<std::pair<eprosima::fastdds::dds::Condition*, std::function<void()>>> handlers_;
  std::vector<Timer> timers_;
  std::atomic<bool> stop_{false};
};

}  // namespace nextview::dds
