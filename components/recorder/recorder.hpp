#pragma once
/// @file
/// `nextview record`: subscribes to the named topics, or to every topic it discovers whose type
/// it knows, and writes each sample's CDR bytes as received (no decode, no re-encode) with its
/// publication and reception times into an MCAP file with the ROS 2 profile.
/// `nextview replay`: publishes such a file again with the original timing.

#include "common/dds/participant.hpp"
#include "components/recorder/mcap.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace nextview::recorder {

struct RecordOptions {
  std::string output_path{"nextview.mcap"};
  /// ROS topic names ("/camera/pose" or "camera/pose"); empty: every topic of a known type.
  std::vector<std::string> topics;
  Compression compression{Compression::kZstd};
  std::size_t chunk_size_bytes{4 << 20};
};

/// Counts of what was recorded, per ROS topic.
struct RecordStats {
  std::map<std::string, std::uint64_t> messages_per_topic;
  std::uint64_t messages = 0;
};

class Recorder {
 public:
  /// @throws McapError when the file cannot be created, dds::DdsError when DDS cannot start.
  Recorder(const dds::DdsConfig& dds_config, const RecordOptions& options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Records until Stop(), then finishes the file (summary, indexes). Run on one thread.
  void Run();
  /// Thread-safe; Run() returns within a few milliseconds.
  void Stop();
  /// Topics subscribed so far (ROS names), for progress output.
  std::size_t subscribed() const { return subscribed_.load(); }
  /// Valid after Run() returned.
  const RecordStats& stats() const { return stats_; }

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<std::size_t> subscribed_{0};
  RecordStats stats_;
};

struct ReplayOptions {
  std::string input_path;
  double rate{1.0};  ///< 2.0 plays twice as fast
  bool loop{false};
  std::vector<std::string> topics;  ///< ROS names; empty: all
  double start_offset_s{0.0};       ///< skip this much from the start of the recording
  /// Before playing, wait up to this long for every writer to match a reader (0: don't wait).
  double wait_for_readers_s{2.0};
  /// Publish the recording's time on /clock this often (Hz; 0: not), as `ros2 bag play --clock`.
  double clock_hz{0.0};
};

struct ReplayStats {
  std::uint64_t published = 0;
  double duration_s = 0;
};

/// @throws McapError for unreadable files, std::invalid_argument for bad options.
ReplayStats Replay(const dds::DdsConfig& dds_config, const ReplayOptions& options, const std::atomic<bool>& stop);

}  // namespace nextview::recorder
