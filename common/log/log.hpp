#pragma once
/// @file
/// Structured logging for every component: one stderr sink, a named logger per component,
/// and rate-limited reporting of bad input ("logged once per kind").

#include "common/config/config.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace nextview::log {

/// The `log:` config section.
struct LogConfig {
  std::string level{"info"};
  template <class V>
  void Visit(V& v) {
    v("level", level, "log level of every component",
      config::OneOf{{"trace", "debug", "info", "warn", "error", "critical", "off"}});
  }
};

/// The logger named `name` ("camera", "runner", ...), created on first use with the
/// project's format: ISO time, level, [name], message. Thread-safe.
std::shared_ptr<spdlog::logger> Get(const std::string& name);

/// Sets the level of every logger, current and future ("trace" ... "off").
/// @throws std::invalid_argument for an unknown level name.
void SetLevel(const std::string& level);

/// Logs the first occurrence of each kind of problem at once and later ones at most once
/// per `period`, with the count suppressed in between. Thread-safe.
class RateLimited {
 public:
  explicit RateLimited(std::shared_ptr<spdlog::logger> logger,
                       std::chrono::steady_clock::duration period = std::chrono::seconds(5));
  /// Warns about `message` of `kind` unless one of that kind was logged within the period.
  void Warn(const std::string& kind, const std::string& message);

 private:
  struct Entry {
    std::chrono::steady_clock::time_point last;
    std::uint64_t suppressed = 0;
  };
  std::shared_ptr<spdlog::logger> logger_;
  std::chrono::steady_clock::duration period_;
  std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

}  // namespace nextview::log
