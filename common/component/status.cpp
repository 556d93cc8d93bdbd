#include "common/component/status.hpp"

#include <utility>
#include <vector>

#include <unistd.h>

namespace nextview::component {

StatusReporter::StatusReporter(std::string component)
    : component_(std::move(component)), rate_limited_log_(log::Get(component_)) {}

std::atomic<std::uint64_t>& StatusReporter::Counter(const std::string& name) {
  std::lock_guard lock(mutex_);
  auto& counter = counters_[name];
  if (!counter) counter = std::make_unique<std::atomic<std::uint64_t>>(0);
  return *counter;
}

void StatusReporter::Gauge(const std::string& name, std::function<std::uint64_t()> read) {
  std::lock_guard lock(mutex_);
  gauges_[name] = std::move(read);
}

void StatusReporter::Reject(const std::string& kind, const std::string& message) {
  Counter("rejected." + kind).fetch_add(1);
  errors_total_.fetch_add(1);
  {
    std::lock_guard lock(mutex_);
    last_error_ = kind + ": " + message;
  }
  rate_limited_log_.Warn(kind, message);
}

std::string StatusReporter::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

nextview_msgs::msg::ComponentStatus StatusReporter::Snapshot(std::uint8_t state) const {
  nextview_msgs::msg::ComponentStatus status;
  StampNow(status.header().stamp());
  status.component_name(component_);
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  status.host(host);
  status.pid(static_cast<std::uint32_t>(getpid()));
  status.state(state);
  status.uptime_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count());
  // Gauges are read outside the lock: one may take a lock of its own component, which may be
  // held by a thread that is registering a gauge here.
  std::vector<std::pair<std::string, std::function<std::uint64_t()>>> gauges;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [name, counter] : counters_) {
      nextview_msgs::msg::StatusCounter entry;
      entry.name(name);
      entry.value(counter->load());
      status.counters().push_back(entry);
    }
    gauges.assign(gauges_.begin(), gauges_.end());
    status.last_error(last_error_);
  }
  for (const auto& [name, read] : gauges) {
    nextview_msgs::msg::StatusCounter entry;
    entry.name(name);
    entry.value(read());
    status.counters().push_back(entry);
  }
  status.errors_total(errors_total_.load());
  return status;
}

void StampNow(builtin_interfaces::msg::Time& stamp) {
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(since_epoch).count();
  stamp.sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  stamp.nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
}

}  // namespace nextview::component
