#include "common/dds/topic_tap.hpp"

#include "common/dds/duration.hpp"
#include "common/dds/ros2_schema.hpp"
#include "common/dds/topic_names.hpp"
#include "common/log/log.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace nextview::dds {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

/// How long Run() waits for data before it looks at discovery, reading requests and Stop().
constexpr std::chrono::milliseconds kPollInterval{200};

std::uint64_t ToNs(const rtps::Time_t& t) {
  if (t.seconds() < 0) return 0;
  return static_cast<std::uint64_t>(t.seconds()) * 1'000'000'000ull + t.nanosec();
}

std::string NormalizeRosTopic(const std::string& topic) {
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

}  // namespace

class TopicTap::Impl : public fdds::DomainParticipantListener {
 public:
  Impl(const DdsConfig& dds_config, const std::string& participant_name, TopicTapOptions options)
      : options_(std::move(options)), log_(log::Get(participant_name)) {
    for (const auto& t : options_.topics) wanted_.insert(NormalizeRosTopic(t));
    DdsConfig all_endpoints = dds_config;
    all_endpoints.discovery_super_client = true;
    participant_ = std::make_unique<Participant>(all_endpoints, participant_name);
    waitset_.attach_condition(wake_);
    participant_->native().set_listener(this, fdds::StatusMask::none());
  }

  ~Impl() override {
    participant_->native().set_listener(nullptr);
    for (auto& t : topics_)
      if (t.reader) waitset_.detach_condition(t.reader->condition());
    waitset_.detach_condition(wake_);
    topics_.clear();
    participant_.reset();
  }

  // Discovery thread: only queue; readers are made on the Run() thread.
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    Event event;
    event.writer = info.info.guid();
    if (info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) {
      event.appeared = true;
      event.dds_topic = info.info.topicName().to_string();
      event.dds_type = info.info.typeName().to_string();
      event.reliable = info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
      event.transient_local = info.info.m_qos.m_durability.kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    } else if (info.status != rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      return;
    }
    {
      std::lock_guard lock(mutex_);
      events_.push_back(std::move(event));
    }
    wake_.set_trigger_value(true);
  }

  void Run(const TopicTapHandlers& handlers) {
    // Give discovery a moment so every writer already on the domain is known before a topic's
    // reader QoS is chosen (a reader must not ask for more than any writer offers).
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    fdds::ConditionSeq active;
    while (!stop_.load()) {
      ApplyEvents(handlers);
      ApplyReadingRequests();
      active.clear();
      waitset_.wait(active, ToDdsDuration(kPollInterval));
      wake_.set_trigger_value(false);
      for (std::size_t i = 0; i < topics_.size(); ++i) Drain(i, handlers);
      if (handlers.idle) handlers.idle();
    }
    for (std::size_t i = 0; i < topics_.size(); ++i) Drain(i, handlers);
  }

  void Stop() {
    stop_.store(true);
    wake_.set_trigger_value(true);
  }

  void SetReading(std::size_t topic_index, bool read) {
    {
      std::lock_guard lock(mutex_);
      reading_requests_.emplace_back(topic_index, read);
    }
    wake_.set_trigger_value(true);
  }

 private:
  struct Event {
    rtps::GUID_t writer;
    bool appeared{false};
    std::string dds_topic, dds_type;
    bool reliable{false}, transient_local{false};
  };
  struct Topic {
    TappedTopic info;
    std::set<rtps::GUID_t> writers;
    /// topic_appeared was called and topic_vanished not since.
    bool announced{false};
    bool want_reading{false};
    std::unique_ptr<RawReader> reader;
  };

  void ApplyEvents(const TopicTapHandlers& handlers) {
    std::vector<Event> events;
    {
      std::lock_guard lock(mutex_);
      events.assign(events_.begin(), events_.end());
      events_.clear();
    }
    // In the order discovery reported them: a writer may come and go, or one replace another,
    // within one batch. A new topic's reader asks only for what all its writers in the batch offer.
    std::map<std::string, std::vector<const Event*>> offers_by_topic;
    for (const auto& e : events)
      if (e.appeared) offers_by_topic[e.dds_topic].push_back(&e);
    for (const auto& e : events) {
      if (e.appeared) {
        Adopt(e, offers_by_topic[e.dds_topic], handlers);
        continue;
      }
      const auto owner = writer_topic_.find(e.writer);
      if (owner == writer_topic_.end()) continue;
      const std::size_t index = owner->second;
      auto& topic = topics_[index];
      topic.writers.erase(e.writer);
      writer_topic_.erase(owner);
      if (topic.writers.empty() && topic.announced) {
        topic.announced = false;
        if (handlers.topic_vanished) handlers.topic_vanished(index);
      }
    }
  }

  /// One writer discovered; `batch_offers` are all writers of its topic in this batch.
  void Adopt(const Event& offer, const std::vector<const Event*>& batch_offers, const TopicTapHandlers& handlers) {
    if (offer.dds_topic.rfind("rt/", 0) != 0) return;  // not a ROS topic
    const std::string ros_topic = ToRosTopicName(offer.dds_topic);
    if (!wanted_.empty() && !wanted_.count(ros_topic)) return;
    auto known = index_by_topic_.find(ros_topic);
    if (known == index_by_topic_.end()) {
      if (!AddTopic(ros_topic, offer.dds_type, batch_offers)) return;
      known = index_by_topic_.find(ros_topic);
    }
    const std::size_t index = known->second;
    auto& topic = topics_[index];
    if (offer.dds_type != topic.info.dds_type) return;
    if (!offer.reliable && topic.info.reliable)
      log_->warn("{}: a best-effort writer joined a topic read as reliable; its samples are not read", ros_topic);
    topic.writers.insert(offer.writer);
    writer_topic_[offer.writer] = index;
    if (!topic.announced) {
      topic.announced = true;
      if (handlers.topic_appeared) handlers.topic_appeared(index, topic.info);
    }
  }

  /// @return false for a type nextview does not know (warned once).
  bool AddTopic(const std::string& ros_topic, const std::string& dds_type, const std::vector<const Event*>& offers) {
    const std::string ros_type = ToRosTypeName(dds_type);
    const auto definition = Ros2MessageDefinition(ros_type);
    if (!definition) {
      if (warned_types_.insert(ros_type).second)
        log_->warn("{}: type {} is unknown to nextview, not read", ros_topic, ros_type);
      return false;
    }
    Topic topic;
    topic.info.ros_topic = ros_topic;
    topic.info.ros_type = ros_type;
    topic.info.dds_type = dds_type;
    topic.info.definition = *definition;
    for (const Event* o : offers) {
      if (o->dds_type != dds_type) continue;
      topic.info.reliable &= o->reliable;
      topic.info.transient_local &= o->transient_local;
      topic.info.writer_qos.emplace_back(o->reliable, o->transient_local);
    }
    topic.want_reading = options_.read_on_appearance;
    const std::size_t index = topics_.size();
    topics_.push_back(std::move(topic));
    index_by_topic_[ros_topic] = index;
    UpdateReader(index);
    return true;
  }

  void ApplyReadingRequests() {
    std::vector<std::pair<std::size_t, bool>> requests;
    {
      std::lock_guard lock(mutex_);
      requests.swap(reading_requests_);
    }
    for (const auto& [index, read] : requests) {
      if (index >= topics_.size()) continue;
      topics_[index].want_reading = read;
      UpdateReader(index);
    }
  }

  void UpdateReader(std::size_t index) {
    auto& topic = topics_[index];
    if (topic.want_reading && !topic.reader) {
      const Qos qos{topic.info.reliable, topic.info.transient_local, options_.depth};
      topic.reader = std::make_unique<RawReader>(*participant_, topic.info.ros_topic, topic.info.dds_type, qos);
      waitset_.attach_condition(topic.reader->condition());
      log_->debug("reading {} ({}, {}{})", topic.info.ros_topic, topic.info.ros_type,
                  topic.info.reliable ? "reliable" : "best effort",
                  topic.info.transient_local ? ", transient local" : "");
    } else if (!topic.want_reading && topic.reader) {
      waitset_.detach_condition(topic.reader->condition());
      topic.reader.reset();
      log_->debug("no longer reading {}", topic.info.ros_topic);
    }
  }

  void Drain(std::size_t index, const TopicTapHandlers& handlers) {
    auto& topic = topics_[index];
    if (!topic.reader) return;
    topic.reader->TakeAll([&](const RawSample& sample, const fdds::SampleInfo& info) {
      if (!handlers.sample) return;
      handlers.sample({index, &sample, ToNs(info.reception_timestamp), ToNs(info.source_timestamp)});
    });
  }

  TopicTapOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<Participant> participant_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition wake_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;  // guards events_ and reading_requests_
  std::deque<Event> events_;
  std::vector<std::pair<std::size_t, bool>> reading_requests_;
  std::set<std::string> wanted_, warned_types_;
  std::vector<Topic> topics_;
  std::map<std::string, std::size_t> index_by_topic_;
  std::map<rtps::GUID_t, std::size_t> writer_topic_;
};

TopicTap::TopicTap(const DdsConfig& dds_config, const std::string& participant_name, TopicTapOptions options)
    : impl_(std::make_unique<Impl>(dds_config, participant_name, std::move(options))) {}
TopicTap::~TopicTap() = default;
void TopicTap::Run(const TopicTapHandlers& handlers) { impl_->Run(handlers); }
void TopicTap::Stop() { impl_->Stop(); }
void TopicTap::SetReading(std::size_t topic_index, bool read) { impl_->SetReading(topic_index, read); }

}  // namespace nextview::dds
