#pragma once
/// @file
/// Runs components in this process: one shared participant, a thread per component, a
/// 1 Hz heartbeat on `nextview/status`, and a clean stop on SIGINT/SIGTERM within a second.

#include "common/component/component.hpp"

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace nextview::component {

/// A wrong command line (unknown component, ...): the CLI exits with status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Blocks SIGINT and SIGTERM in the calling thread and every thread it starts later, so they
/// are taken by WaitForShutdownSignal instead of killing the process. Call first in main().
void BlockShutdownSignals();
/// Waits up to `timeout` for SIGINT/SIGTERM. @return the signal number, or 0 on timeout.
int WaitForShutdownSignal(std::chrono::milliseconds timeout);

struct RunOptions {
  std::vector<std::string> components;
  YAML::Node config_root;
  /// Stop after this long (tests, demos); empty: until a signal or a component finishes.
  std::optional<std::chrono::milliseconds> duration;
};

/// Runs `options.components` until a shutdown signal, the duration, or one of them returns.
/// @return 0 on a clean stop, 1 when a component failed.
/// @throws UsageError for unknown or repeated names, config::ConfigError for bad config,
///         dds::DdsError when DDS cannot start.
int RunComponents(const Registry& registry, const RunOptions& options);

}  // namespace nextview::component
