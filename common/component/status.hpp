#pragma once
/// @file
/// What a component reports on `nextview/status`: counters, errors by kind, the last error.

#include "common/log/log.hpp"

#include "nextview_msgs/msg/ComponentStatus.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace nextview::component {

/// Counters and errors of one component. Counters are registered up front and then bumped
/// lock-free from the component's thread; Reject() may be called from any thread.
class StatusReporter {
 public:
  explicit StatusReporter(std::string component);

  /// A counter named `name`, created at zero on first use; the reference stays valid.
  std::atomic<std::uint64_t>& Counter(const std::string& name);
  /// A value read when the heartbeat is built (e.g. a reader's rejected-sample count).
  void Gauge(const std::string& name, std::function<std::uint64_t()> read);
  /// Tier-3 error: bad input in the steady state. Counts it under "rejected.<kind>" and in
  /// errors_total, keeps it as last_error, logs it rate-limited per kind.
  void Reject(const std::string& kind, const std::string& message);

  std::uint64_t errors_total() const { return errors_total_.load(); }
  std::string last_error() const;
  /// The heartbeat message (header stamp = now).
  nextview_msgs::msg::ComponentStatus Snapshot(std::uint8_t state) const;
  const std::string& component() const { return component_; }

 private:
  std::string component_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<std::atomic<std::uint64_t>>> counters_;
  std::map<std::string, std::function<std::uint64_t()>> gauges_;
  std::atomic<std::uint64_t> errors_total_{0};
  std::string last_error_;
  log::RateLimited rate_limited_log_;
};

/// Fills a builtin_interfaces/Time from the system clock (ROS time).
void StampNow(builtin_interfaces::msg::Time& stamp);

}  // namespace nextview::component
