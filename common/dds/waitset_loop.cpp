#include "common/dds/waitset_loop.hpp"

#include <algorithm>

#include "common/dds/duration.hpp"

namespace nextview::dds {
namespace fdds = eprosima::fastdds::dds;

WaitSetLoop::WaitSetLoop() { waitset_.attach_condition(wake_); }

WaitSetLoop::~WaitSetLoop() {
  for (auto& [condition, handler] : handlers_) waitset_.detach_condition(*condition);
  waitset_.detach_condition(wake_);
}

void WaitSetLoop::OnData(ReaderBase& reader, std::function<void()> on_data) {
  auto& condition = reader.condition();
  waitset_.attach_condition(condition);
  handlers_.emplace_back(&condition, std::move(on_data));
}

void WaitSetLoop::Every(Clock::duration period, std::function<void()> tick) {
  timers_.push_back({period, Clock::time_point{}, std::move(tick)});
}

void WaitSetLoop::Run() {
  const auto start = Clock::now();
  for (auto& timer : timers_) timer.next = start + timer.period;
  // Handlers run for data that arrived before Run() too (the condition stays triggered).
  fdds::ConditionSeq active;
  while (!stop_.load()) {
    auto timeout = std::chrono::nanoseconds(std::chrono::seconds(1));
    const auto now = Clock::now();
    for (const auto& timer : timers_)
      timeout = std::min(timeout, std::chrono::duration_cast<std::chrono::nanoseconds>(timer.next - now));
    if (timeout.count() < 0) timeout = std::chrono::nanoseconds(0);
    active.clear();
    waitset_.wait(active, ToDdsDuration(timeout));
    if (stop_.load()) break;
    for (fdds::Condition* condition : active) {
      for (auto& [attached, handler] : handlers_) {
        if (attached == condition) handler();
      }
    }
    const auto after = Clock::now();
    for (auto& timer : timers_) {
      if (after >= timer.next) {
        timer.tick();
        // Skip missed periods instead of bursting to catch up.
        do timer.next += timer.period;
        while (timer.next <= after);
      }
    }
  }
}

void WaitSetLoop::Stop() {
  stop_.store(true);
  wake_.set_trigger_value(true);
}

}  // namespace nextview::dds
