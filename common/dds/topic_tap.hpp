#pragma once
/// @file
/// Reads every topic of a type nextview knows, as raw serialized samples, following the
/// writers as discovery reports them: what `nextview record` and the Foxglove bridge forward
/// without decoding. It joins the domain with a participant of its own, a discovery-server
/// super client where servers are used, so it hears of every endpoint.

#include "common/dds/participant.hpp"
#include "common/dds/raw_type.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace nextview::dds {

/// One ROS topic of a known type, as its writers offer it.
struct TappedTopic {
  std::string ros_topic;   ///< "/camera/pose"
  std::string ros_type;    ///< "geometry_msgs/msg/PoseStamped"
  std::string dds_type;    ///< "geometry_msgs::msg::dds_::PoseStamped_"
  std::string definition;  ///< the .msg text with its dependencies (rosbag2's schema)
  /// What every writer seen when the topic appeared offers: the reader asks for no more, so
  /// it matches them all.
  bool reliable{true};
  bool transient_local{true};
  /// (reliable, transient_local) of each of those writers.
  std::vector<std::pair<bool, bool>> writer_qos;
};

/// One sample as received.
struct TappedSample {
  std::size_t topic_index{0};  ///< into the topics in order of appearance
  const RawSample* sample{nullptr};
  std::uint64_t log_time_ns{0};      ///< reception, system clock
  std::uint64_t publish_time_ns{0};  ///< the writer's source timestamp
};

struct TopicTapOptions {
  /// ROS topic names ("/camera/pose" or "camera/pose"); empty: every topic of a known type.
  std::vector<std::string> topics;
  /// Read a topic as soon as it appears; otherwise only after SetReading(index, true).
  bool read_on_appearance{true};
  /// Reader history depth: deep, so that the tap is never the reason a sample is lost.
  std::int32_t depth{1000};
};

/// Called on the Run() thread.
struct TopicTapHandlers {
  /// A topic's first writer of a known type was discovered (or it came back after it had none).
  std::function<void(std::size_t topic_index, const TappedTopic&)> topic_appeared;
  /// A topic's last writer left.
  std::function<void(std::size_t topic_index)> topic_vanished;
  std::function<void(const TappedSample&)> sample;
  /// Called about every `idle_period` when nothing else happens, and after each batch.
  std::function<void()> idle;
};

class TopicTap {
 public:
  /// @throws DdsError when the participant cannot be created.
  TopicTap(const DdsConfig& dds_config, const std::string& participant_name, TopicTapOptions options);
  ~TopicTap();
  TopicTap(const TopicTap&) = delete;
  TopicTap& operator=(const TopicTap&) = delete;

  /// Follows discovery and reads until Stop(); the last samples are read before it returns.
  void Run(const TopicTapHandlers& handlers);
  /// Thread-safe; Run() returns within a few milliseconds.
  void Stop();
  /// Thread-safe: starts or ends reading a topic (its DDS reader is created or deleted on the
  /// Run() thread; a transient-local topic then delivers its last samples again).
  void SetReading(std::size_t topic_index, bool read);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::dds
