#include "components/recorder/recorder.hpp"

#include "common/dds/raw_type.hpp"
#include "common/dds/ros2_schema.hpp"
#include "common/dds/topic_tap.hpp"
#include "common/log/log.hpp"
#include "rosgraph_msgs/msg/Clock.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

namespace nextview::recorder {

namespace {

std::string NormalizeRosTopic(const std::string& topic) {
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

/// One writer's QoS as rosbag2 writes it in `offered_qos_profiles` (rmw enum values:
/// reliability 1 reliable / 2 best effort, durability 1 transient local / 2 volatile).
std::string OfferedQosYaml(const std::vector<std::pair<bool, bool>>& writers_reliable_transient) {
  std::ostringstream y;
  for (const auto& [reliable, transient_local] : writers_reliable_transient) {
    y << "- history: 3\n  depth: 0\n  reliability: " << (reliable ? 1 : 2)
      << "\n  durability: " << (transient_local ? 1 : 2)
      << "\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n"
         "    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n"
         "    nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";
  }
  return y.str();
}

}  // namespace

class Recorder::Impl {
 public:
  Impl(const dds::DdsConfig& dds_config, const RecordOptions& options, std::atomic<std::size_t>& subscribed)
      : subscribed_(subscribed),
        log_(log::Get("record")),
        writer_(options.output_path, {options.compression, options.chunk_size_bytes, "ros2", "nextview"}),
        tap_(dds_config, "nextview_record", {options.topics, true, 1000}) {}

  void Run(RecordStats& stats) {
    dds::TopicTapHandlers handlers;
    handlers.topic_appeared = [&](std::size_t index, const dds::TappedTopic& topic) {
      if (index < channels_.size()) return;  // back after its writers had gone: same channel
      if (!schema_ids_.count(topic.ros_type))
        schema_ids_[topic.ros_type] = writer_.AddSchema(topic.ros_type, "ros2msg", topic.definition);
      channels_.push_back(
          {topic.ros_topic, writer_.AddChannel(schema_ids_[topic.ros_type], topic.ros_topic, "cdr",
                                               {{"offered_qos_profiles", OfferedQosYaml(topic.writer_qos)}})});
      subscribed_.fetch_add(1);
      log_->info("recording {} ({}, {}{})", topic.ros_topic, topic.ros_type,
                 topic.reliable ? "reliable" : "best effort", topic.transient_local ? ", transient local" : "");
    };
    handlers.sample = [&](const dds::TappedSample& s) {
      auto& channel = channels_[s.topic_index];
      McapMessage m;
      m.channel_id = channel.id;
      m.sequence = channel.sequence++;
      m.log_time_ns = s.log_time_ns;
      m.publish_time_ns = s.publish_time_ns;
      m.data = s.sample->bytes;
      writer_.Write(m);
      ++stats.messages_per_topic[channel.ros_topic];
      ++stats.messages;
    };
    tap_.Run(handlers);
    writer_.Close();
  }

  void Stop() { tap_.Stop(); }

 private:
  /// An MCAP channel per tapped topic, in the tap's order.
  struct Channel {
    std::string ros_topic;
    std::uint16_t id;
    std::uint32_t sequence = 0;
  };

  std::atomic<std::size_t>& subscribed_;
  std::shared_ptr<spdlog::logger> log_;
  McapWriter writer_;
  dds::TopicTap tap_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::vector<Channel> channels_;
};

Recorder::Recorder(const dds::DdsConfig& dds_config, const RecordOptions& options)
    : impl_(std::make_unique<Impl>(dds_config, options, subscribed_)) {}
Recorder::~Recorder() = default;
void Recorder::Run() { impl_->Run(stats_); }
void Recorder::Stop() { impl_->Stop(); }

namespace {

/// Reliability and durability of the first offer in rosbag2's offered_qos_profiles YAML.
dds::Qos QosFromMetadata(const std::map<std::string, std::string>& metadata) {
  dds::Qos qos = dds::Qos::Default();
  const auto it = metadata.find("offered_qos_profiles");
  if (it == metadata.end()) return qos;
  try {
    const YAML::Node profiles = YAML::Load(it->second);
    if (profiles.IsSequence() && profiles.size() > 0) {
      qos.reliable = profiles[0]["reliability"].as<int>(1) != 2;
      qos.transient_local = profiles[0]["durability"].as<int>(2) == 1;
    }
  } catch (const YAML::Exception&) {
    // Foreign metadata we cannot read: the ROS 2 default is a safe choice.
  }
  qos.depth = qos.transient_local ? 1 : 100;
  return qos;
}

}  // namespace

ReplayStats Replay(const dds::DdsConfig& dds_config, const ReplayOptions& options, const std::atomic<bool>& stop) {
  if (!(options.rate > 0)) throw std::invalid_argument("--rate must be positive");
  if (options.start_offset_s < 0) throw std::invalid_argument("--start-offset-s must not be negative");
  auto log = log::Get("replay");
  McapReader reader(options.input_path);
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;
  const bool complete =
      reader.ReadAll([&](const McapSchema& s) { schemas[s.id] = s; }, [&](const McapChannel& c) { channels[c.id] = c; },
                     [&](const McapMessage& m) { messages.push_back(m); });
  if (!complete) log->warn("{} was cut short; replaying its {} complete messages", options.input_path, messages.size());
  std::stable_sort(messages.begin(), messages.end(),
                   [](const McapMessage& a, const McapMessage& b) { return a.log_time_ns < b.log_time_ns; });

  std::set<std::string> wanted;
  for (const auto& t : options.topics) wanted.insert(NormalizeRosTopic(t));
  dds::Participant participant(dds_config, "nextview_replay");
  std::map<std::uint16_t, std::unique_ptr<dds::RawWriter>> writers;
  for (const auto& [id, channel] : channels) {
    if (!wanted.empty() && !wanted.count(channel.topic)) continue;
    const auto schema = schemas.find(channel.schema_id);
    if (schema == schemas.end() || channel.message_encoding != "cdr") {
      log->warn("{}: not a ROS 2 CDR channel, skipped", channel.topic);
      continue;
    }
    writers[id] = std::make_unique<dds::RawWriter>(participant, channel.topic, dds::DdsTypeName(schema->second.name),
                                                   QosFromMetadata(channel.metadata));
  }
  std::optional<dds::Writer<rosgraph_msgs::msg::Clock>> clock;
  if (options.clock_hz > 0) clock.emplace(participant, "clock", dds::Qos::SensorData());
  if (options.wait_for_readers_s > 0) {
    const auto wait = std::chrono::milliseconds(static_cast<long>(options.wait_for_readers_s * 1000));
    for (auto& [id, w] : writers) w->WaitForMatched(1, wait);
    if (clock) clock->WaitForMatched(1, wait);
    // Matching is seen by the writer first; give the readers' side a moment to match back, or
    // the first samples of a volatile topic can be lost.
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ReplayStats stats;
  if (messages.empty() || writers.empty()) return stats;
  const std::uint64_t first_ns =
      messages.front().log_time_ns + static_cast<std::uint64_t>(options.start_offset_s * 1e9);
  // The recording's time at `now` of a pass that started at `pass_start`, on /clock.
  const auto clock_period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options.clock_hz > 0 ? 1.0 / options.clock_hz : 1.0));
  const auto publish_clock = [&](std::chrono::steady_clock::time_point pass_start,
                                 std::chrono::steady_clock::time_point now) {
    const double elapsed_ns = std::chrono::duration<double, std::nano>(now - pass_start).count() * options.rate;
    const std::uint64_t t = first_ns + static_cast<std::uint64_t>(std::max(0.0, elapsed_ns));
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(static_cast<std::int32_t>(t / 1'000'000'000ull));
    c.clock().nanosec(static_cast<std::uint32_t>(t % 1'000'000'000ull));
    clock->Write(c);
  };
  const auto started = std::chrono::steady_clock::now();
  do {
    const auto pass_start = std::chrono::steady_clock::now();
    auto next_clock = pass_start;
    for (const auto& m : messages) {
      if (stop.load()) break;
      if (m.log_time_ns < first_ns) continue;
      const auto it = writers.find(m.channel_id);
      if (it == writers.end()) continue;
      const auto due = pass_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                        static_cast<double>(m.log_time_ns - first_ns) / options.rate));
      // Ticks of the clock due before this message (the sleep is cut at each).
      while (clock && next_clock <= due && !stop.load()) {
        std::this_thread::sleep_until(next_clock);
        publish_clock(pass_start, next_clock);
        next_clock += clock_period;
      }
      std::this_thread::sleep_until(due);
      it->second->Write({m.data});
      ++stats.published;
    }
  } while (options.loop && !stop.load());
  stats.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  // The last samples must reach reliable readers before the writers go away.
  for (auto& [id, w] : writers) w->WaitForAcknowledgments(std::chrono::seconds(2));
  return stats;
}

}  // namespace nextview::recorder
