#pragma once
/// @file
/// What is on the domain: every writer and reader that discovery reports, by topic and type
/// (behind `nextview topics`).

#include "common/dds/participant.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace nextview::dds {

/// One topic seen on the domain.
struct DiscoveredTopic {
  std::string dds_name;   ///< e.g. rt/camera/pose
  std::string type_name;  ///< DDS type name, e.g. geometry_msgs::msg::dds_::PoseStamped_
  int writers = 0;
  int readers = 0;
};

/// Joins the domain with a participant of its own and records discovered endpoints.
/// Thread-safe: discovery callbacks arrive on Fast DDS threads.
class TopicDiscovery {
 public:
  explicit TopicDiscovery(const DdsConfig& config);
  ~TopicDiscovery();
  /// Topics seen so far, sorted by name (a topic with several types appears once per type).
  std::vector<DiscoveredTopic> Topics() const;
  /// Collects for `duration`, then returns Topics().
  std::vector<DiscoveredTopic> CollectFor(std::chrono::milliseconds duration) const;

 private:
  class Listener;
  std::unique_ptr<Listener> listener_;
  std::unique_ptr<Participant> participant_;
};

}  // namespace nextview::dds
