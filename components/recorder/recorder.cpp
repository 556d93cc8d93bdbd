#include "components/recorder/recorder.hpp"

#include "common/dds/duration.hpp"
#include "common/dds/raw_type.hpp"
#include "common/log/log.hpp"
#include "components/recorder/ros2_schema.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <algorithm>
#include <deque>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace nextview::recorder {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

/// How long the recording thread waits for data before it checks for new writers and a stop.
constexpr std::chrono::milliseconds kStopCheckInterval{200};

std::uint64_t ToNs(const eprosima::fastrtps::rtps::Time_t& t) {
  if (t.seconds() < 0) return 0;
  return static_cast<std::uint64_t>(t.seconds()) * 1'000'000'000ull + t.nanosec();
}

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

class Recorder::Impl : public fdds::DomainParticipantListener {
 public:
  Impl(const dds::DdsConfig& dds_config, const RecordOptions& options, std::atomic<std::size_t>& subscribed)
      : options_(options),
        subscribed_(subscribed),
        log_(log::Get("record")),
        writer_(options.output_path, {options.compression, options.chunk_size_bytes, "ros2", "nextview"}) {
    for (const auto& t : options.topics) wanted_.insert(NormalizeRosTopic(t));
    dds::DdsConfig all_endpoints = dds_config;  // it records topics as it discovers them
    all_endpoints.discovery_super_client = true;
    participant_ = std::make_unique<dds::Participant>(all_endpoints, "nextview_record");
    waitset_.attach_condition(wake_);
    participant_->native().set_listener(this, fdds::StatusMask::none());
  }

  ~Impl() override {
    participant_->native().set_listener(nullptr);
    for (auto& s : subscriptions_) waitset_.detach_condition(s.reader->condition());
    waitset_.detach_condition(wake_);
    subscriptions_.clear();
    participant_.reset();
  }

  // Discovery thread: only queue; readers are created on the recording thread.
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    Offer offer{info.info.topicName().to_string(), info.info.typeName().to_string(),
                info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS,
                info.info.m_qos.m_durability.kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS};
    {
      std::lock_guard lock(mutex_);
      offers_.push_back(std::move(offer));
    }
    wake_.set_trigger_value(true);
  }

  void Run(RecordStats& stats) {
    // Give discovery a moment so every writer already on the domain is known before we pick
    // each topic's reader QoS (a reader must not ask for more than any writer offers).
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    fdds::ConditionSeq active;
    while (!stop_.load()) {
      AdoptOffers();
      active.clear();
      waitset_.wait(active, dds::ToDdsDuration(kStopCheckInterval));
      wake_.set_trigger_value(false);
      for (auto& s : subscriptions_) Drain(s, stats);
    }
    for (auto& s : subscriptions_) Drain(s, stats);
    writer_.Close();
  }

  void Stop() {
    stop_.store(true);
    wake_.set_trigger_value(true);
  }

 private:
  struct Offer {
    std::string dds_topic, dds_type;
    bool reliable, transient_local;
  };
  struct Subscription {
    std::string ros_topic;
    std::uint16_t channel;
    std::uint32_t sequence = 0;
    std::unique_ptr<dds::RawReader> reader;
  };

  void AdoptOffers() {
    std::vector<Offer> offers;
    {
      std::lock_guard lock(mutex_);
      offers.assign(offers_.begin(), offers_.end());
      offers_.clear();
    }
    // Group this batch per topic: the reader asks only for what every writer offers.
    std::map<std::string, std::vector<Offer>> by_topic;
    for (auto& o : offers) by_topic[o.dds_topic].push_back(o);
    for (auto& [dds_topic, topic_offers] : by_topic) {
      const std::string ros_topic = dds::ToRosTopicName(dds_topic);
      if (dds_topic.rfind("rt/", 0) != 0) continue;  // not a ROS topic
      if (!wanted_.empty() && !wanted_.count(ros_topic)) continue;
      if (subscribed_topics_.count(ros_topic)) {
        for (const auto& o : topic_offers) {
          if (o.reliable != topic_qos_[ros_topic].first && !topic_qos_[ros_topic].first) continue;
          if (!o.reliable && topic_qos_[ros_topic].first)
            log_->warn("{}: a best-effort writer joined a topic recorded as reliable; its samples are not recorded",
                       ros_topic);
        }
        continue;
      }
      const std::string ros_type = dds::ToRosTypeName(topic_offers.front().dds_type);
      const auto definition = Ros2MessageDefinition(ros_type);
      if (!definition) {
        if (!warned_types_.count(ros_type))
          log_->warn("{}: type {} is unknown to nextview, not recorded", ros_topic, ros_type);
        warned_types_.insert(ros_type);
        continue;
      }
      bool reliable = true, transient_local = true;
      std::vector<std::pair<bool, bool>> qos_list;
      for (const auto& o : topic_offers) {
        reliable &= o.reliable;
        transient_local &= o.transient_local;
        qos_list.emplace_back(o.reliable, o.transient_local);
      }
      topic_qos_[ros_topic] = {reliable, transient_local};
      if (!schema_ids_.count(ros_type)) schema_ids_[ros_type] = writer_.AddSchema(ros_type, "ros2msg", *definition);
      Subscription s;
      s.ros_topic = ros_topic;
      s.channel = writer_.AddChannel(schema_ids_[ros_type], ros_topic, "cdr",
                                     {{"offered_qos_profiles", OfferedQosYaml(qos_list)}});
      // Deep history: the recorder must never be the reason a sample is lost.
      dds::Qos qos{reliable, transient_local, 1000};
      s.reader = std::make_unique<dds::RawReader>(*participant_, ros_topic, topic_offers.front().dds_type, qos);
      waitset_.attach_condition(s.reader->condition());
      subscriptions_.push_back(std::move(s));
      subscribed_topics_.insert(ros_topic);
      subscribed_.fetch_add(1);
      log_->info("recording {} ({}, {}{})", ros_topic, ros_type, reliable ? "reliable" : "best effort",
                 transient_local ? ", transient local" : "");
    }
  }

  void Drain(Subscription& s, RecordStats& stats) {
    s.reader->TakeAll([&](const dds::RawSample& sample, const fdds::SampleInfo& info) {
      McapMessage m;
      m.channel_id = s.channel;
      m.sequence = s.sequence++;
      m.log_time_ns = ToNs(info.reception_timestamp);
      m.publish_time_ns = ToNs(info.source_timestamp);
      m.data = sample.bytes;
      writer_.Write(m);
      ++stats.messages_per_topic[s.ros_topic];
      ++stats.messages;
    });
  }

  RecordOptions options_;
  std::atomic<std::size_t>& subscribed_;
  std::shared_ptr<spdlog::logger> log_;
  McapWriter writer_;
  std::unique_ptr<dds::Participant> participant_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition wake_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::deque<Offer> offers_;
  std::set<std::string> wanted_, subscribed_topics_, warned_types_;
  std::map<std::string, std::pair<bool, bool>> topic_qos_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::vector<Subscription> subscriptions_;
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
    writers[id] = std::make_unique<dds::RawWriter>(participant, channel.topic, DdsTypeName(schema->second.name),
                                                   QosFromMetadata(channel.metadata));
  }
  if (options.wait_for_readers_s > 0) {
    for (auto& [id, w] : writers)
      w->WaitForMatched(1, std::chrono::milliseconds(static_cast<long>(options.wait_for_readers_s * 1000)));
    // Matching is seen by the writer first; give the readers' side a moment to match back, or
    // the first samples of a volatile topic can be lost.
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ReplayStats stats;
  if (messages.empty() || writers.empty()) return stats;
  const std::uint64_t first_ns =
      messages.front().log_time_ns + static_cast<std::uint64_t>(options.start_offset_s * 1e9);
  const auto started = std::chrono::steady_clock::now();
  do {
    const auto pass_start = std::chrono::steady_clock::now();
    for (const auto& m : messages) {
      if (stop.load()) break;
      if (m.log_time_ns < first_ns) continue;
      const auto it = writers.find(m.channel_id);
      if (it == writers.end()) continue;
      const auto due = pass_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                        static_cast<double>(m.log_time_ns - first_ns) / options.rate));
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
