#pragma once
/// @file
/// A Foxglove WebSocket protocol server (`foxglove.websocket.v1`, also offered as
/// `foxglove.sdk.v1`) with no DDS in it: channels are advertised and removed, payloads sent to
/// the clients that subscribed, and each client gets its own bounded send queue, so a client
/// that stops reading loses its own oldest large samples and never slows DDS or other clients.
/// websocketpp (with standalone asio) and nlohmann-json stay inside ws_server.cpp.
///
/// Plain C++17: ws_server.cpp is compiled as C++17 because websocketpp 0.8.2 does not compile
/// as C++20, and it includes this header.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace nextview::foxglove {

using ChannelId = std::uint32_t;

/// One topic as Foxglove sees it.
struct ChannelInfo {
  std::string topic;            ///< ROS name, "/camera/left/image_raw"
  std::string encoding{"cdr"};  ///< message encoding
  std::string schema_name;      ///< "sensor_msgs/msg/Image"
  std::string schema;           ///< the full .msg text with its dependencies
  std::string schema_encoding{"ros2msg"};
  /// Large best-effort data (images, clouds): the first to go when a client falls behind.
  /// Others (status, plan, scene model) are kept as long as the hard limit allows.
  bool droppable{false};
};

struct ServerOptions {
  std::string address{"127.0.0.1"};  ///< what to bind; "0.0.0.0" for every interface
  std::uint16_t port{8765};          ///< 0: an ephemeral port (port() tells which)
  std::string name{"nextview"};      ///< serverInfo's name
  /// Bytes queued per client beyond which droppable samples are dropped, oldest first.
  /// Non-droppable samples may fill the queue to twice this, then their channel's oldest go.
  std::size_t send_buffer_limit_bytes{10u << 20};
  /// Accept client advertisements and messages (the `clientPublish` capability).
  bool client_publish{false};
  /// Clients at once; one more is refused with HTTP 503 (each may queue twice the buffer limit).
  std::size_t max_clients{16};
  /// Offer the `time` capability (replay): BroadcastTime() then sends time frames.
  bool time_capability{false};
};

/// Per client, what it was sent and what it could not be sent.
struct ClientStats {
  std::string remote;              ///< "127.0.0.1:53211"
  std::uint64_t messages_sent{0};  ///< message data frames handed to the socket
  /// Bytes waiting in this client's queue; about 2 MiB more and two frames may sit in the socket layer (websocketpp
  /// stops counting a frame once its write starts).
  std::uint64_t bytes_queued{0};
  std::uint64_t bytes_queued_peak{0};  ///< the most bytes_queued has been
  /// Dropped samples by topic; dropped status messages count under "(status)", time frames
  /// under "(time)".
  std::map<std::string, std::uint64_t> dropped_by_topic;
  std::uint64_t protocol_errors{0};  ///< malformed or unknown requests from this client
};

struct ServerStats {
  std::uint64_t clients_connected_total{0};
  std::vector<ClientStats> clients;  ///< connected now
  std::uint64_t protocol_errors_total{0};
  /// Dropped samples of every client, past and present, by topic.
  std::map<std::string, std::uint64_t> dropped_by_topic;
};

/// A message a client published on one of its advertised channels (client_publish only).
struct ClientPublication {
  std::string topic;
  std::string encoding;  ///< as the client advertised it, not checked against "cdr"
  std::string schema_name;
  std::vector<std::uint8_t> payload;
};

class Server {
 public:
  /// Binds and starts the IO thread.
  /// @throws std::runtime_error "cannot listen on <address>:<port>: <reason>" when binding fails.
  explicit Server(ServerOptions options);
  /// Closes every connection and joins the IO thread, within about a second even when a
  /// client has stopped reading.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The bound port (the ephemeral one when ServerOptions::port was 0).
  [[nodiscard]] std::uint16_t port() const;

  /// Advertises to every client (now and later). Ids are never reused. Thread-safe.
  ChannelId AddChannel(const ChannelInfo& channel);
  /// Unadvertises; subscriptions to it end, and its samples still queued are discarded (not
  /// counted as drops). Thread-safe; unknown ids are ignored.
  void RemoveChannel(ChannelId channel);
  /// Queues `size` bytes at `data` (a serialized sample, CDR encapsulation header included) for
  /// each client subscribed to `channel`, stamped `log_time_ns`. The bytes are copied once,
  /// only when someone is subscribed, and shared by every client. Thread-safe, never blocks on
  /// a client; unknown channels are ignored.
  void Send(ChannelId channel, std::uint64_t log_time_ns, const std::uint8_t* data, std::size_t size);
  /// As above, without the copy: the buffer is shared by the client queues until sent.
  void Send(ChannelId channel, std::uint64_t log_time_ns, std::shared_ptr<const std::vector<std::uint8_t>> payload);
  /// Whether any client is subscribed (so the caller can skip work). Thread-safe.
  [[nodiscard]] bool HasSubscribers(ChannelId channel) const;
  /// With time_capability: a time frame to every client; without it, nothing. Thread-safe.
  void BroadcastTime(std::uint64_t time_ns);

  /// Called on the IO thread when the first client subscribes to a channel or the last one
  /// unsubscribes or disconnects; not for a channel RemoveChannel ended. Set before clients
  /// connect. The handler may call the other members. Handlers should not throw; an exception
  /// from one is swallowed, losing that call only.
  void OnSubscribersChanged(std::function<void(ChannelId, bool has_subscribers)> handler);
  /// Called on the IO thread when a client subscribes to a channel that already has other
  /// subscribers (a latched topic's last samples must reach it too).
  void OnSubscriberJoined(std::function<void(ChannelId)> handler);
  /// Called on the IO thread for each client publication (client_publish only). Keep it short:
  /// every client waits while it runs.
  void OnClientPublication(std::function<void(const ClientPublication&)> handler);

  /// Thread-safe.
  [[nodiscard]] ServerStats Stats() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::foxglove
