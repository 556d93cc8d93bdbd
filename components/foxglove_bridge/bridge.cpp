#include "components/foxglove_bridge/bridge.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <algorithm>
#include <chrono>
#include <set>

#include "common/config/section.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/dds/topic_tap.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

namespace nextview::foxglove {
namespace {

constexpr const char* kPoseStampedType = "geometry_msgs/msg/PoseStamped";
constexpr const char* kClockType = "rosgraph_msgs/msg/Clock";
/// How often the drop counts on the status topic follow the server's.
constexpr std::chrono::seconds kDropCountPeriod{1};

std::string NormalizeRosTopic(const std::string& topic) {
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

/// A message of type `Msg` from CDR bytes (encapsulation header first).
/// @throws std::invalid_argument when the bytes do not decode.
template <class Msg, class PubSubType>
Msg Decode(const std::vector<std::uint8_t>& payload, const char* type_name) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t serialized(static_cast<std::uint32_t>(payload.size()));
  std::copy(payload.begin(), payload.end(), serialized.data);
  serialized.length = static_cast<std::uint32_t>(payload.size());
  Msg message;
  if (payload.size() < 4 || !type.deserialize(&serialized, &message))
    throw std::invalid_argument("the " + std::to_string(payload.size()) + " bytes are not a CDR " + type_name);
  return message;
}

}  // namespace

void FoxgloveBridge::Config::Validate() const {
  if (address.empty()) throw config::ConfigError("address", "must not be empty");
  for (const auto& t : client_publish_topics)
    if (t.empty()) throw config::ConfigError("client_publish_topics", "must not hold an empty topic name");
}

FoxgloveBridge::FoxgloveBridge(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::LoadSection<Config>(context.config_root, name)),
      world_(world::LoadWorld(context.config_root)),
      advertised_(status().Counter("advertised")),
      forwarded_(status().Counter("forwarded")),
      client_published_(status().Counter("client_published")) {
  ServerOptions options;
  options.address = config_.address;
  options.port = static_cast<std::uint16_t>(config_.port);
  options.send_buffer_limit_bytes = config_.send_buffer_limit_bytes;
  options.max_clients = static_cast<std::size_t>(config_.max_clients);
  options.client_publish = config_.client_publish;
  options.time_capability = config_.use_sim_time;
  dds::TopicTapOptions tap_options;
  tap_options.topics = config_.topics;
  tap_options.read_on_appearance = false;  // a topic is read only while someone watches it
  // Shallow: a reader the bridge cannot keep up with should lose samples, not pile them up.
  tap_options.depth = 10;
  try {
    tap_ = std::make_unique<dds::TopicTap>(participant().config(), "nextview_" + name, tap_options);
    server_ = std::make_unique<Server>(options);
  } catch (const std::exception& e) {
    if (config_.required) throw;
    server_.reset();
    tap_.reset();
    status().Reject("start", e.what());
    log().warn("{}: {}; running on without a live view", name, e.what());
    return;
  }
  if (config_.client_publish) {
    for (const auto& topic : config_.client_publish_topics)
      client_writers_[NormalizeRosTopic(topic)] =
          std::make_unique<dds::Writer<geometry_msgs::msg::PoseStamped>>(participant(), topic, dds::Qos::Default());
    server_->OnClientPublication([this](const ClientPublication& p) { OnClientPublication(p); });
  }
  server_->OnSubscribersChanged([this](ChannelId channel, bool has_subscribers) {
    std::lock_guard lock(mutex_);
    const auto it = topic_by_channel_.find(channel);
    if (it == topic_by_channel_.end()) return;
    if (it->second != clock_topic_) tap_->SetReading(it->second, has_subscribers);
  });
  // A latched topic's last samples reach a later subscriber through a new reader (DDS delivers
  // them to it; the clients already watching get them again).
  server_->OnSubscriberJoined([this](ChannelId channel) {
    std::lock_guard lock(mutex_);
    const auto it = topic_by_channel_.find(channel);
    if (it == topic_by_channel_.end() || !latched_[it->second] || it->second == clock_topic_) return;
    tap_->SetReading(it->second, false);
    tap_->SetReading(it->second, true);
  });
  status().Gauge("clients", [this] { return server_ ? server_->Stats().clients.size() : 0; });
  log().info("{}: Foxglove WebSocket server on ws://{}:{}{}", name, config_.address, server_->port(),
             config_.client_publish ? ", clients may publish goal poses" : "");
}

FoxgloveBridge::~FoxgloveBridge() {
  // The server's callbacks use the tap: the server goes first.
  server_.reset();
  tap_.reset();
}

std::uint16_t FoxgloveBridge::port() const { return server_ ? server_->port() : 0; }

void FoxgloveBridge::Stop() {
  if (tap_) tap_->Stop();
  Component::Stop();
}

void FoxgloveBridge::Run() {
  if (!tap_) {  // no live view: nothing to do but wait for the stop
    Component::Run();
    return;
  }
  const std::set<std::string> droppable(config_.droppable_types.begin(), config_.droppable_types.end());
  auto next_drop_count = std::chrono::steady_clock::now();
  dds::TopicTapHandlers handlers;
  handlers.topic_appeared = [&](std::size_t index, const dds::TappedTopic& topic) {
    ChannelInfo channel;
    channel.topic = topic.ros_topic;
    channel.schema_name = topic.ros_type;
    channel.schema = topic.definition;
    channel.droppable = droppable.count(topic.ros_type) > 0;
    // Held across AddChannel: a client may subscribe as soon as it is advertised, and its
    // subscription must find the channel's topic (the server calls handlers under no lock).
    std::lock_guard lock(mutex_);
    const ChannelId id = server_->AddChannel(channel);
    if (channel_by_topic_.size() <= index) {
      channel_by_topic_.resize(index + 1);
      latched_.resize(index + 1, false);
    }
    channel_by_topic_[index] = id;
    latched_[index] = topic.transient_local;
    topic_by_channel_[id] = index;
    advertised_.fetch_add(1);
    log().debug("{}: offering {} ({})", name(), topic.ros_topic, topic.ros_type);
    if (config_.use_sim_time && topic.ros_topic == "/clock" && topic.ros_type == kClockType) {
      clock_topic_ = index;
      tap_->SetReading(index, true);
    }
  };
  handlers.topic_vanished = [&](std::size_t index) {
    ChannelId id = 0;
    {
      std::lock_guard lock(mutex_);
      if (index >= channel_by_topic_.size() || !channel_by_topic_[index]) return;
      id = *channel_by_topic_[index];
      channel_by_topic_[index].reset();
      topic_by_channel_.erase(id);
    }
    tap_->SetReading(index, false);
    server_->RemoveChannel(id);
  };
  handlers.sample = [&](const dds::TappedSample& s) {
    std::optional<ChannelId> id;
    {
      std::lock_guard lock(mutex_);
      if (s.topic_index < channel_by_topic_.size()) id = channel_by_topic_[s.topic_index];
    }
    if (!id) return;
    if (s.topic_index == clock_topic_) BroadcastClock(s.sample->bytes);
    if (!server_->HasSubscribers(*id)) return;
    // With sim time, messages are stamped on the clock Foxglove shows (as ROS's bridge does).
    const std::uint64_t log_time_ns = config_.use_sim_time && sim_time_ns_ > 0 ? sim_time_ns_ : s.log_time_ns;
    server_->Send(*id, log_time_ns, s.sample->bytes.data(), s.sample->bytes.size());
    forwarded_.fetch_add(1);
  };
  handlers.idle = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_drop_count) return;
    next_drop_count = now + kDropCountPeriod;
    UpdateDropCounters();
  };
  tap_->Run(handlers);
}

void FoxgloveBridge::UpdateDropCounters() {
  const ServerStats stats = server_->Stats();
  std::vector<std::string> new_keys;
  {
    std::lock_guard lock(drops_mutex_);
    // A client keeps the lowest free slot while it is connected ("client1", ...), so there are
    // as many per-client gauges as clients at once, not as many as ever connected.
    std::set<std::string> connected;
    for (const auto& client : stats.clients) connected.insert(client.remote);
    std::erase_if(client_slots_, [&](const auto& entry) { return !connected.count(entry.first); });
    for (const auto& client : stats.clients) {
      if (client_slots_.count(client.remote)) continue;
      int slot = 1;
      for (bool taken = true; taken; ++slot) {
        taken = false;
        for (const auto& [remote, s] : client_slots_) taken |= s == slot;
        if (!taken) break;
      }
      client_slots_[client.remote] = slot;
      log().info("{}: client{} is {}", name(), slot, client.remote);
    }
    for (auto& [key, value] : drops_)
      if (key.rfind("client", 0) == 0) value = 0;  // a slot counts for its present client
    const auto set = [&](const std::string& key, std::uint64_t value) {
      if (!drops_.count(key)) new_keys.push_back(key);
      drops_[key] = value;
    };
    for (const auto& [topic, n] : stats.dropped_by_topic) set(topic, n);
    for (const auto& client : stats.clients)
      for (const auto& [topic, n] : client.dropped_by_topic)
        set("client" + std::to_string(client_slots_[client.remote]) + " " + topic, n);
  }
  // Registered without drops_mutex_ held: the heartbeat reads these gauges under none of ours.
  for (const auto& key : new_keys)
    status().Gauge("dropped." + key, [this, key] {
      std::lock_guard lock(drops_mutex_);
      return drops_[key];
    });
}

void FoxgloveBridge::BroadcastClock(const std::vector<std::uint8_t>& bytes) {
  try {
    const auto clock = Decode<rosgraph_msgs::msg::Clock, rosgraph_msgs::msg::ClockPubSubType>(bytes, kClockType);
    if (clock.clock().sec() < 0) throw std::invalid_argument("a negative time");
    sim_time_ns_ = static_cast<std::uint64_t>(clock.clock().sec()) * 1'000'000'000ull + clock.clock().nanosec();
    server_->BroadcastTime(sim_time_ns_);
  } catch (const std::exception& e) {
    status().Reject("clock", std::string("/clock: ") + e.what());
  }
}

void FoxgloveBridge::OnClientPublication(const ClientPublication& publication) {
  const std::string topic = NormalizeRosTopic(publication.topic);
  const auto writer = client_writers_.find(topic);
  try {
    if (writer == client_writers_.end()) throw std::invalid_argument("clients may not publish on " + topic);
    if (publication.schema_name != kPoseStampedType)
      throw std::invalid_argument(topic + " takes " + kPoseStampedType + ", not '" + publication.schema_name + "'");
    if (publication.encoding != "cdr")
      throw std::invalid_argument(topic + ": encoding '" + publication.encoding + "', only cdr is taken");
    auto pose = Decode<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType>(publication.payload,
                                                                                                   kPoseStampedType);
    (void)convert::FromPoseMsg(pose.pose(), topic + ".pose");  // finite, a unit quaternion
    if (pose.header().frame_id().empty()) pose.header().frame_id(world_.frame);
    if (pose.header().frame_id() != world_.frame)
      throw std::invalid_argument(topic + ": frame '" + pose.header().frame_id() + "', goals are in the world frame '" +
                                  world_.frame + "'");
    writer->second->Write(pose);
    client_published_.fetch_add(1);
    log().info("{}: a client published a goal pose on {}", name(), topic);
  } catch (const std::exception& e) {
    status().Reject("client_publication", e.what());
  }
}

}  // namespace nextview::foxglove
