#include "common/log/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <stdexcept>

namespace nextview::log {
namespace {

std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}

spdlog::level::level_enum& CurrentLevel() {
  static spdlog::level::level_enum level = spdlog::level::info;
  return level;
}

spdlog::sink_ptr SharedSink() {
  // stderr: stdout stays free for a command's actual output (`nextview topics`, bench tables).
  static spdlog::sink_ptr sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  return sink;
}

}  // namespace

std::shared_ptr<spdlog::logger> Get(const std::string& name) {
  std::lock_guard lock(RegistryMutex());
  if (auto existing = spdlog::get(name)) return existing;
  auto logger = std::make_shared<spdlog::logger>(name, SharedSink());
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%-5l%$ [%n] %v");
  logger->set_level(CurrentLevel());
  spdlog::register_logger(logger);
  return logger;
}

void SetLevel(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    throw std::invalid_argument("log level '" + level +
                                "' is not one of trace, debug, info, warn, error, critical, off");
  }
  std::lock_guard lock(RegistryMutex());
  CurrentLevel() = parsed;
  spdlog::set_level(parsed);
}

RateLimited::RateLimited(std::shared_ptr<spdlog::logger> logger, std::chrono::steady_clock::duration period)
    : logger_(std::move(logger)), period_(period) {}

void RateLimited::Warn(const std::string& kind, const std::string& message) {
  const auto now = std::chrono::steady_clock::now();
  std::uint64_t suppressed = 0;
  {
    std::lock_guard lock(mutex_);
    auto [it, inserted] = entries_.try_emplace(kind);
    Entry& entry = it->second;
    if (!inserted && now - entry.last < period_) {
      ++entry.suppressed;
      return;
    }
    suppressed = entry.suppressed;
    entry.suppressed = 0;
    entry.last = now;
  }
  if (suppressed > 0) {
    logger_->warn("{}: {} ({} more of this kind since the last report)", kind, message, suppressed);
  } else {
    logger_->warn("{}: {}", kind, message);
  }
}

}  // namespace nextview::log
