#pragma once
/// @file
/// `nextview run foxglove_bridge`: the live view. Every topic of a known type on the domain is
/// offered to Foxglove over its WebSocket protocol (ws_server.hpp) as writers come and go,
/// with the ROS 2 message definition as schema; a topic is read from DDS only while a client
/// subscribes to it, and its samples are passed on as received (CDR, not decoded). Clients may
/// publish goal poses when that is enabled. Options and how to connect:
/// components/foxglove_bridge/README.md.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/component/component.hpp"
#include "common/world/world.hpp"
#include "components/foxglove_bridge/ws_server.hpp"
#include "geometry_msgs/msg/PoseStamped.h"

namespace nextview::dds {
class TopicTap;
}

namespace nextview::foxglove {

class FoxgloveBridge final : public component::Component {
 public:
  struct Config {
    std::string address{"127.0.0.1"};
    int port{8765};
    std::uint64_t send_buffer_limit_bytes{10u << 20};
    int max_clients{16};
    /// ROS topic names to offer; empty: every topic of a known type.
    std::vector<std::string> topics;
    /// Types whose samples go first when a client falls behind (large, best-effort data).
    std::vector<std::string> droppable_types{"sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage",
                                             "sensor_msgs/msg/PointCloud2"};
    bool client_publish{false};
    /// Topics a client may publish on (geometry_msgs/msg/PoseStamped, in the world frame).
    std::vector<std::string> client_publish_topics{"/nextview/goal_pose"};
    /// When the port cannot be bound: end the process (true) or run on without a server.
    bool required{true};
    /// Foxglove's time follows /clock (a replay with --clock), through the protocol's `time`.
    bool use_sim_time{false};

    template <class V>
    void Visit(V& v) {
      using config::Range;
      v("address", address, "address to listen on: 127.0.0.1 (this host only) or 0.0.0.0 (every interface)");
      v("port", port, "WebSocket port (0: any free port, logged)", Range<int>{0, 65535});
      v("send_buffer_limit_bytes", send_buffer_limit_bytes,
        "per client: bytes queued beyond which images and clouds are dropped, oldest first",
        Range<std::uint64_t>{1u << 16, std::uint64_t{1} << 32});
      v("max_clients", max_clients, "clients at once (each may queue twice send_buffer_limit_bytes)",
        Range<int>{1, 1024});
      v("topics", topics, "ROS topic names to offer; empty: every topic of a known type");
      v("droppable_types", droppable_types, "ROS types dropped first for a client that falls behind");
      v("client_publish", client_publish, "let clients publish goal poses (Foxglove's 3D panel)");
      v("client_publish_topics", client_publish_topics,
        "topics clients may publish geometry_msgs/msg/PoseStamped on, when client_publish is on");
      v("required", required, "a port that cannot be bound ends the process (false: run on without a server)");
      v("use_sim_time", use_sim_time,
        "Foxglove's time follows /clock (`nextview replay --clock`), through the protocol's time capability");
    }
    /// @throws config::ConfigError naming the field.
    void Validate() const;
  };

  FoxgloveBridge(const std::string& name, component::Context& context);
  ~FoxgloveBridge() override;
  void Run() override;
  void Stop() override;

  /// The port listened on (after construction; 0 when no server runs).
  [[nodiscard]] std::uint16_t port() const;

 private:
  void OnClientPublication(const ClientPublication& publication);
  void UpdateDropCounters();
  /// A /clock sample as Foxglove's time (use_sim_time).
  void BroadcastClock(const std::vector<std::uint8_t>& bytes);

  Config config_;
  world::WorldConfig world_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<dds::TopicTap> tap_;

  /// Tap topic index <-> channel, guarded by mutex_ (the tap's thread and the server's).
  std::mutex mutex_;
  std::vector<std::optional<ChannelId>> channel_by_topic_;
  std::vector<bool> latched_;  ///< by tap topic index: transient local
  /// The tap's index of /clock, read while use_sim_time whether or not a client watches it.
  std::optional<std::size_t> clock_topic_;
  /// The latest /clock time (use_sim_time; tap thread only).
  std::uint64_t sim_time_ns_{0};
  std::map<ChannelId, std::size_t> topic_by_channel_;
  /// Dropped samples by topic and by "client<slot> topic", as the status gauges read them.
  std::mutex drops_mutex_;
  std::map<std::string, std::uint64_t> drops_;
  std::map<std::string, int> client_slots_;  ///< remote address -> slot, while connected

  std::map<std::string, std::unique_ptr<dds::Writer<geometry_msgs::msg::PoseStamped>>> client_writers_;
  std::atomic<std::uint64_t>& advertised_;
  std::atomic<std::uint64_t>& forwarded_;
  std::atomic<std::uint64_t>& client_published_;
};

}  // namespace nextview::foxglove
