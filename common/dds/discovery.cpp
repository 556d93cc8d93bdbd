#include "common/dds/discovery.hpp"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <mutex>
#include <set>
#include <thread>

namespace nextview::dds {
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

class TopicDiscovery::Listener : public fdds::DomainParticipantListener {
 public:
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    Update(info.info.topicName().to_string(), info.info.typeName().to_string(), info.info.guid(),
           info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER, true);
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    Update(info.info.topicName().to_string(), info.info.typeName().to_string(), info.info.guid(),
           info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER, false);
  }

  std::vector<DiscoveredTopic> Topics() const {
    std::lock_guard lock(mutex_);
    std::map<std::pair<std::string, std::string>, DiscoveredTopic> topics;
    for (const auto& [guid, endpoint] : endpoints_) {
      auto& topic = topics[{endpoint.topic, endpoint.type}];
      topic.dds_name = endpoint.topic;
      topic.type_name = endpoint.type;
      (endpoint.is_writer ? topic.writers : topic.readers) += 1;
    }
    std::vector<DiscoveredTopic> out;
    for (auto& [key, topic] : topics) out.push_back(topic);
    return out;
  }

 private:
  struct Endpoint {
    std::string topic, type;
    bool is_writer;
  };
  void Update(std::string topic, std::string type, const rtps::GUID_t& guid, bool discovered, bool is_writer) {
    std::lock_guard lock(mutex_);
    std::ostringstream key;
    key << guid;
    if (discovered) {
      endpoints_[key.str()] = {std::move(topic), std::move(type), is_writer};
    } else {
      endpoints_.erase(key.str());
    }
  }
  mutable std::mutex mutex_;
  std::map<std::string, Endpoint> endpoints_;
};

TopicDiscovery::TopicDiscovery(const DdsConfig& config) : listener_(std::make_unique<Listener>()) {
  DdsConfig all_endpoints = config;
  all_endpoints.discovery_super_client = true;
  participant_ = std::make_unique<Participant>(all_endpoints, "nextview_topics");
  // Discovery callbacks only: no data callbacks on this participant.
  participant_->native().set_listener(listener_.get(), fdds::StatusMask::none());
}

TopicDiscovery::~TopicDiscovery() {
  participant_->native().set_listener(nullptr);
  participant_.reset();
}

std::vector<DiscoveredTopic> TopicDiscovery::Topics() const { return listener_->Topics(); }

std::vector<DiscoveredTopic> TopicDiscovery::CollectFor(std::chrono::milliseconds duration) const {
  std::this_thread::sleep_for(duration);
  return Topics();
}

}  // namespace nextview::dds
