// Compiled as C++17: websocketpp 0.8.2 does not compile as C++20.
#include "components/foxglove_bridge/ws_server.hpp"

#include "components/foxglove_bridge/client_queue.hpp"
#include "components/foxglove_bridge/protocol.hpp"

// websocketpp and asio come from /usr/include, system headers, so -Werror and the project's
// warnings stay out of them.
#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

namespace nextview::foxglove {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using ConnectionHdl = websocketpp::connection_hdl;
using Message = websocketpp::config::asio::message_type;

/// What websocketpp may hold of a client's data beyond our queue. Its own buffer is unbounded,
/// so frames move from our queue (where the drop policy applies) only while it is below this.
constexpr std::size_t kSocketWatermarkBytes = 1u << 20;
/// How often a backlogged client is looked at again: websocketpp does not say when a write
/// completed, so the IO thread polls while some queue is not empty.
constexpr std::chrono::milliseconds kRetryInterval{2};
/// How long the destructor lets close handshakes run before it stops the IO thread anyway
/// (a client that stopped reading never acknowledges).
constexpr std::chrono::milliseconds kShutdownGrace{250};

const char* const kDataEncodings[] = {"cdr"};

std::string SessionId() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(now).count());
}

/// Runs a handler of the server's user. One that throws loses that call only: the exception
/// must not unwind through websocketpp, which would leave the connection unread.
template <typename Call>
void CallUserHandler(Call&& call) {
  try {
    call();
  } catch (...) {
  }
}

struct SubscribersChanged {
  ChannelId channel;
  bool has_subscribers;
  /// A client subscribed to a channel that already had subscribers.
  bool joined_others = false;
};

}  // namespace

class Server::Impl {
 public:
  explicit Impl(ServerOptions options);
  ~Impl();

  std::uint16_t port() const { return port_; }
  ChannelId AddChannel(const ChannelInfo& channel);
  void RemoveChannel(ChannelId channel);
  void Send(ChannelId channel, std::uint64_t log_time_ns, std::shared_ptr<const std::vector<std::uint8_t>> payload);
  bool HasSubscribers(ChannelId channel) const;
  void BroadcastTime(std::uint64_t time_ns);
  void OnSubscribersChanged(std::function<void(ChannelId, bool)> handler);
  void OnSubscriberJoined(std::function<void(ChannelId)> handler);
  void OnClientPublication(std::function<void(const ClientPublication&)> handler);
  ServerStats Stats() const;

 private:
  struct Client {
    Client(ConnectionHdl handle, std::string remote_endpoint, std::size_t limit_bytes)
        : hdl(std::move(handle)), remote(std::move(remote_endpoint)), queue(limit_bytes, 2 * limit_bytes) {}

    ConnectionHdl hdl;
    std::string remote;
    ClientQueue queue;
    std::map<protocol::SubscriptionId, ChannelId> channel_by_subscription;
    std::map<ChannelId, protocol::SubscriptionId> subscription_by_channel;
    std::map<protocol::ClientChannelId, protocol::ClientChannel> advertised;
    std::uint64_t messages_sent{0};
    std::uint64_t protocol_errors{0};
    bool flush_posted{false};  ///< a Flush of this client is waiting in the io_context
  };
  using ClientPtr = std::shared_ptr<Client>;
  using ClientMap = std::map<ConnectionHdl, ClientPtr, std::owner_less<ConnectionHdl>>;

  // websocketpp handlers, on the IO thread.
  bool Validate(ConnectionHdl hdl);
  void HandleOpen(ConnectionHdl hdl);
  void HandleClose(ConnectionHdl hdl);
  void HandleMessage(ConnectionHdl hdl, WsServer::message_ptr message);
  void HandleText(const ClientPtr& client, const std::string& text);
  void HandleBinary(const ClientPtr& client, const std::string& data);

  // Client requests (IO thread); each takes the lock. Subscribe and Unsubscribe add the channels
  // whose subscriber count went to or from 0 to `changed`, for the handler to hear without the lock.
  void Subscribe(Client& client, const protocol::Subscribe& request, std::vector<SubscribersChanged>& changed);
  void Unsubscribe(Client& client, const protocol::Unsubscribe& request, std::vector<SubscribersChanged>& changed);
  void Advertise(Client& client, const protocol::ClientAdvertise& request);
  void Unadvertise(Client& client, const protocol::ClientUnadvertise& request);
  /// A status message to `client` only, counted. @pre mutex_ held
  void ReportError(Client& client, protocol::StatusLevel level, const std::string& message);
  void NotifySubscribersChanged(const std::vector<SubscribersChanged>& changed);

  /// Queues `frame` for `client` and returns whether a Flush must be posted. @pre mutex_ held
  static bool Enqueue(Client& client, Frame frame);
  /// Posts a Flush for each of `clients` (called without the lock).
  void PostFlushes(const std::vector<ConnectionHdl>& clients);
  /// Moves `hdl`'s queued frames into websocketpp while its buffer is below the watermark.
  void Flush(const ConnectionHdl& hdl);
  void FlushAll();
  void ArmRetry();
  void SendFrame(WsServer::connection_ptr& connection, const Frame& frame);

  void BeginShutdown();

  const ServerOptions options_;
  asio::io_context io_context_;
  WsServer server_;
  asio::executor_work_guard<asio::io_context::executor_type> work_guard_;
  asio::steady_timer retry_timer_;
  asio::steady_timer shutdown_timer_;
  std::uint16_t port_{0};
  const std::string session_id_;

  // IO thread only.
  bool retry_armed_{false};
  bool stopping_{false};

  /// Guards what follows and every Client. Held briefly: never while calling websocketpp, copying
  /// a payload into it, or calling a user handler, so Send() waits for nothing slow.
  mutable std::mutex mutex_;
  ClientMap clients_;
  std::atomic<ChannelId> next_channel_id_{1};
  std::map<ChannelId, ChannelInfo> channels_;
  std::map<ChannelId, std::string> topic_by_channel_;  ///< every channel ever, for drop counts
  std::map<ChannelId, std::size_t> subscriber_count_;  ///< only channels with subscribers
  std::map<ChannelId, std::uint64_t> dropped_by_departed_;
  std::uint64_t clients_connected_total_{0};
  std::uint64_t protocol_errors_total_{0};
  std::function<void(ChannelId, bool)> subscribers_changed_handler_;
  std::function<void(ChannelId)> subscriber_joined_handler_;
  std::function<void(const ClientPublication&)> client_publication_handler_;

  std::thread thread_;
};

Server::Impl::Impl(ServerOptions options)
    : options_(std::move(options)),
      work_guard_(asio::make_work_guard(io_context_)),
      retry_timer_(io_context_),
      shutdown_timer_(io_context_),
      session_id_(SessionId()) {
  const std::string where = options_.address + ":" + std::to_string(options_.port);
  if (options_.send_buffer_limit_bytes == 0) {
    throw std::invalid_argument("foxglove server on " + where + ": send_buffer_limit_bytes must be positive");
  }
  server_.clear_access_channels(websocketpp::log::alevel::all);
  server_.clear_error_channels(websocketpp::log::elevel::all);
  server_.init_asio(&io_context_);
  server_.set_reuse_addr(true);
  // Client requests are small JSON or a goal pose; websocketpp's default would take 32 MB.
  server_.set_max_message_size(1u << 20);
  server_.set_validate_handler([this](ConnectionHdl hdl) { return Validate(std::move(hdl)); });
  server_.set_open_handler([this](ConnectionHdl hdl) { HandleOpen(std::move(hdl)); });
  server_.set_close_handler([this](ConnectionHdl hdl) { HandleClose(std::move(hdl)); });
  server_.set_message_handler(
      [this](ConnectionHdl hdl, WsServer::message_ptr message) { HandleMessage(std::move(hdl), std::move(message)); });
  server_.set_socket_init_handler([](ConnectionHdl, asio::ip::tcp::socket& socket) {
    // Small status and control messages should not wait for Nagle.
    asio::error_code ignored;
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  });

  asio::error_code ec;
  const asio::ip::address address = asio::ip::make_address(options_.address, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  server_.listen(asio::ip::tcp::endpoint(address, options_.port), ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  port_ = server_.get_local_endpoint(ec).port();
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  server_.start_accept(ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());

  thread_ = std::thread([this] {
    for (;;) {
      try {
        io_context_.run();
        return;
      } catch (const std::exception&) {
        // Out of memory in one handler, say: that callback is lost, the server carries on.
      }
    }
  });
}

Server::Impl::~Impl() {
  asio::post(io_context_, [this] { BeginShutdown(); });
  thread_.join();
}

void Server::Impl::BeginShutdown() {
  stopping_ = true;
  work_guard_.reset();
  retry_timer_.cancel();
  asio::error_code ignored;
  server_.stop_listening(ignored);
  std::vector<ConnectionHdl> open;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& entry : clients_) open.push_back(entry.first);
  }
  if (open.empty()) {
    io_context_.stop();
    return;
  }
  for (const ConnectionHdl& hdl : open) {
    server_.close(hdl, websocketpp::close::status::going_away, "server shutting down", ignored);
  }
  shutdown_timer_.expires_after(kShutdownGrace);
  shutdown_timer_.async_wait([this](const asio::error_code&) { io_context_.stop(); });
}

// ---- Channels and samples (any thread) ----

ChannelId Server::Impl::AddChannel(const ChannelInfo& channel) {
  const ChannelId id = next_channel_id_++;
  const std::string advertise = protocol::EncodeAdvertise({{id, channel}});
  std::vector<ConnectionHdl> to_flush;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    channels_.emplace(id, channel);
    topic_by_channel_.emplace(id, channel.topic);
    for (auto& [hdl, client] : clients_) {
      if (Enqueue(*client, Frame{FrameKind::kControl, 0, false, advertise, nullptr})) to_flush.push_back(hdl);
    }
  }
  PostFlushes(to_flush);
  return id;
}

void Server::Impl::RemoveChannel(ChannelId channel) {
  const std::string unadvertise = protocol::EncodeUnadvertise({channel});
  std::vector<ConnectionHdl> to_flush;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (channels_.erase(channel) == 0) return;
    subscriber_count_.erase(channel);
    for (auto& [hdl, client] : clients_) {
      const auto subscription = client->subscription_by_channel.find(channel);
      if (subscription != client->subscription_by_channel.end()) {
        client->channel_by_subscription.erase(subscription->second);
        client->subscription_by_channel.erase(subscription);
        client->queue.DiscardChannel(channel);
      }
      if (Enqueue(*client, Frame{FrameKind::kControl, 0, false, unadvertise, nullptr})) to_flush.push_back(hdl);
    }
  }
  PostFlushes(to_flush);
}

void Server::Impl::Send(ChannelId channel, std::uint64_t log_time_ns,
                        std::shared_ptr<const std::vector<std::uint8_t>> payload) {
  if (!payload) return;
  std::vector<ConnectionHdl> to_flush;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto info = channels_.find(channel);
    if (info == channels_.end() || subscriber_count_.count(channel) == 0) return;
    for (auto& [hdl, client] : clients_) {
      const auto subscription = client->subscription_by_channel.find(channel);
      if (subscription == client->subscription_by_channel.end()) continue;
      Frame frame{FrameKind::kData, channel, info->second.droppable,
                  protocol::EncodeMessageDataHeader(subscription->second, log_time_ns), payload};
      if (Enqueue(*client, std::move(frame))) to_flush.push_back(hdl);
    }
  }
  PostFlushes(to_flush);
}

bool Server::Impl::HasSubscribers(ChannelId channel) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return subscriber_count_.count(channel) > 0;
}

void Server::Impl::BroadcastTime(std::uint64_t time_ns) {
  if (!options_.time_capability) return;
  const std::string time = protocol::EncodeTime(time_ns);
  std::vector<ConnectionHdl> to_flush;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [hdl, client] : clients_) {
      if (Enqueue(*client, Frame{FrameKind::kTime, 0, true, time, nullptr})) to_flush.push_back(hdl);
    }
  }
  PostFlushes(to_flush);
}

void Server::Impl::OnSubscriberJoined(std::function<void(ChannelId)> handler) {
  const std::lock_guard<std::mutex> lock(mutex_);
  subscriber_joined_handler_ = std::move(handler);
}

void Server::Impl::OnSubscribersChanged(std::function<void(ChannelId, bool)> handler) {
  const std::lock_guard<std::mutex> lock(mutex_);
  subscribers_changed_handler_ = std::move(handler);
}

void Server::Impl::OnClientPublication(std::function<void(const ClientPublication&)> handler) {
  const std::lock_guard<std::mutex> lock(mutex_);
  client_publication_handler_ = std::move(handler);
}

ServerStats Server::Impl::Stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto topic_of = [this](ChannelId key) -> std::string {
    if (key == kStatusDropKey) return "(status)";
    if (key == kTimeDropKey) return "(time)";
    const auto it = topic_by_channel_.find(key);
    return it == topic_by_channel_.end() ? std::to_string(key) : it->second;
  };
  ServerStats stats;
  stats.clients_connected_total = clients_connected_total_;
  stats.protocol_errors_total = protocol_errors_total_;
  for (const auto& [key, count] : dropped_by_departed_) stats.dropped_by_topic[topic_of(key)] += count;
  for (const auto& entry : clients_) {
    const Client& client = *entry.second;
    ClientStats client_stats;
    client_stats.remote = client.remote;
    client_stats.messages_sent = client.messages_sent;
    client_stats.bytes_queued = client.queue.bytes();
    client_stats.bytes_queued_peak = client.queue.peak_bytes();
    client_stats.protocol_errors = client.protocol_errors;
    for (const auto& [key, count] : client.queue.dropped()) {
      client_stats.dropped_by_topic[topic_of(key)] += count;
      stats.dropped_by_topic[topic_of(key)] += count;
    }
    stats.clients.push_back(std::move(client_stats));
  }
  return stats;
}

// ---- Connections (IO thread) ----

bool Server::Impl::Validate(ConnectionHdl hdl) {
  const WsServer::connection_ptr connection = server_.get_con_from_hdl(hdl);
  const std::string subprotocol = protocol::SelectSubprotocol(connection->get_requested_subprotocols());
  // Refused handshakes get websocketpp's default answer, 400 Bad Request.
  if (subprotocol.empty() || stopping_) return false;
  {
    // Each client may hold twice the send buffer limit: their number bounds the memory.
    const std::lock_guard<std::mutex> lock(mutex_);
    if (clients_.size() >= options_.max_clients) {
      connection->set_status(websocketpp::http::status_code::service_unavailable);
      return false;
    }
  }
  connection->select_subprotocol(subprotocol);
  return true;
}

void Server::Impl::HandleOpen(ConnectionHdl hdl) {
  const WsServer::connection_ptr connection = server_.get_con_from_hdl(hdl);
  auto client = std::make_shared<Client>(hdl, connection->get_remote_endpoint(), options_.send_buffer_limit_bytes);

  protocol::ServerInfo info;
  info.name = options_.name;
  if (options_.client_publish) info.capabilities.emplace_back("clientPublish");
  if (options_.time_capability) info.capabilities.emplace_back("time");
  info.supported_encodings.assign(std::begin(kDataEncodings), std::end(kDataEncodings));
  info.session_id = session_id_;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    Enqueue(*client, Frame{FrameKind::kControl, 0, false, protocol::EncodeServerInfo(info), nullptr});
    Enqueue(*client, Frame{FrameKind::kControl, 0, false, protocol::EncodeAdvertise(channels_), nullptr});
    clients_.emplace(hdl, client);
    ++clients_connected_total_;
  }
  Flush(hdl);
}

void Server::Impl::HandleClose(ConnectionHdl hdl) {
  std::vector<SubscribersChanged> changed;
  bool last = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = clients_.find(hdl);
    if (it == clients_.end()) return;
    const Client& client = *it->second;
    for (const auto& [key, count] : client.queue.dropped()) dropped_by_departed_[key] += count;
    for (const auto& entry : client.subscription_by_channel) {
      const auto count = subscriber_count_.find(entry.first);
      if (count != subscriber_count_.end() && --count->second == 0) {
        subscriber_count_.erase(count);
        changed.push_back({entry.first, false});
      }
    }
    clients_.erase(it);
    last = clients_.empty();
  }
  NotifySubscribersChanged(changed);
  if (stopping_ && last) io_context_.stop();
}

void Server::Impl::HandleMessage(ConnectionHdl hdl, WsServer::message_ptr message) {
  ClientPtr client;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = clients_.find(hdl);
    if (it == clients_.end()) return;
    client = it->second;
  }
  if (message->get_opcode() == websocketpp::frame::opcode::text) {
    HandleText(client, message->get_payload());
  } else {
    HandleBinary(client, message->get_payload());
  }
  Flush(hdl);
}

void Server::Impl::HandleText(const ClientPtr& client, const std::string& text) {
  const protocol::TextRequest request = protocol::ParseTextMessage(text);
  std::vector<SubscribersChanged> changed;
  if (const auto* error = std::get_if<protocol::ParseError>(&request)) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ReportError(*client, protocol::LevelOf(error->kind), error->message);
  } else if (const auto* subscribe = std::get_if<protocol::Subscribe>(&request)) {
    Subscribe(*client, *subscribe, changed);
  } else if (const auto* unsubscribe = std::get_if<protocol::Unsubscribe>(&request)) {
    Unsubscribe(*client, *unsubscribe, changed);
  } else if (const auto* advertise = std::get_if<protocol::ClientAdvertise>(&request)) {
    Advertise(*client, *advertise);
  } else if (const auto* unadvertise = std::get_if<protocol::ClientUnadvertise>(&request)) {
    Unadvertise(*client, *unadvertise);
  }
  NotifySubscribersChanged(changed);
}

void Server::Impl::HandleBinary(const ClientPtr& client, const std::string& data) {
  const protocol::BinaryRequest request =
      protocol::ParseBinaryMessage(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  ClientPublication publication;
  std::function<void(const ClientPublication&)> handler;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto* error = std::get_if<protocol::ParseError>(&request)) {
      ReportError(*client, protocol::LevelOf(error->kind), error->message);
      return;
    }
    const auto& message = std::get<protocol::ClientMessageData>(request);
    if (!options_.client_publish) {
      ReportError(*client, protocol::StatusLevel::kError,
                  "client message data refused: this server does not offer capability \"clientPublish\"");
      return;
    }
    const auto channel = client->advertised.find(message.channel_id);
    if (channel == client->advertised.end()) {
      ReportError(*client, protocol::StatusLevel::kError,
                  "client message data on channel " + std::to_string(message.channel_id) +
                      ", which this client has not advertised");
      return;
    }
    publication.topic = channel->second.topic;
    publication.encoding = channel->second.encoding;
    publication.schema_name = channel->second.schema_name;
    publication.payload.assign(message.payload, message.payload + message.payload_bytes);
    handler = client_publication_handler_;
  }
  if (handler) CallUserHandler([&] { handler(publication); });
}

void Server::Impl::Subscribe(Client& client, const protocol::Subscribe& request,
                             std::vector<SubscribersChanged>& changed) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const protocol::Subscription& subscription : request.subscriptions) {
    const std::string ids =
        "subscription " + std::to_string(subscription.id) + ", channel " + std::to_string(subscription.channel_id);
    if (channels_.count(subscription.channel_id) == 0) {
      ReportError(client, protocol::StatusLevel::kError, "subscribe (" + ids + "): no such channel");
      continue;
    }
    if (client.channel_by_subscription.count(subscription.id) > 0) {
      ReportError(client, protocol::StatusLevel::kError, "subscribe (" + ids + "): subscription id already in use");
      continue;
    }
    const auto existing = client.subscription_by_channel.find(subscription.channel_id);
    if (existing != client.subscription_by_channel.end()) {
      ReportError(client, protocol::StatusLevel::kError,
                  "subscribe (" + ids + "): already subscribed as subscription " + std::to_string(existing->second));
      continue;
    }
    client.channel_by_subscription.emplace(subscription.id, subscription.channel_id);
    client.subscription_by_channel.emplace(subscription.channel_id, subscription.id);
    const bool first = ++subscriber_count_[subscription.channel_id] == 1;
    changed.push_back({subscription.channel_id, true, !first});
  }
}

void Server::Impl::Unsubscribe(Client& client, const protocol::Unsubscribe& request,
                               std::vector<SubscribersChanged>& changed) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const protocol::SubscriptionId id : request.subscription_ids) {
    const auto subscription = client.channel_by_subscription.find(id);
    if (subscription == client.channel_by_subscription.end()) {
      ReportError(client, protocol::StatusLevel::kError,
                  "unsubscribe (subscription " + std::to_string(id) + "): no such subscription");
      continue;
    }
    const ChannelId channel = subscription->second;
    client.channel_by_subscription.erase(subscription);
    client.subscription_by_channel.erase(channel);
    client.queue.DiscardChannel(channel);
    const auto count = subscriber_count_.find(channel);
    if (count != subscriber_count_.end() && --count->second == 0) {
      subscriber_count_.erase(count);
      changed.push_back({channel, false});
    }
  }
}

void Server::Impl::Advertise(Client& client, const protocol::ClientAdvertise& request) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!options_.client_publish) {
    ReportError(client, protocol::StatusLevel::kError,
                "advertise refused: this server does not offer capability \"clientPublish\"");
    return;
  }
  for (const protocol::ClientChannel& channel : request.channels) {
    if (!client.advertised.emplace(channel.id, channel).second) {
      ReportError(client, protocol::StatusLevel::kError,
                  "advertise (client channel " + std::to_string(channel.id) + "): channel id already advertised");
    }
  }
}

void Server::Impl::Unadvertise(Client& client, const protocol::ClientUnadvertise& request) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!options_.client_publish) {
    ReportError(client, protocol::StatusLevel::kError,
                "unadvertise refused: this server does not offer capability \"clientPublish\"");
    return;
  }
  for (const protocol::ClientChannelId id : request.channel_ids) {
    if (client.advertised.erase(id) == 0) {
      ReportError(client, protocol::StatusLevel::kError,
                  "unadvertise (client channel " + std::to_string(id) + "): channel not advertised");
    }
  }
}

void Server::Impl::ReportError(Client& client, protocol::StatusLevel level, const std::string& message) {
  ++client.protocol_errors;
  ++protocol_errors_total_;
  Enqueue(client, Frame{FrameKind::kStatus, 0, true, protocol::EncodeStatus(level, message), nullptr});
}

void Server::Impl::NotifySubscribersChanged(const std::vector<SubscribersChanged>& changed) {
  if (changed.empty()) return;
  std::function<void(ChannelId, bool)> handler;
  std::function<void(ChannelId)> joined;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    handler = subscribers_changed_handler_;
    joined = subscriber_joined_handler_;
  }
  for (const SubscribersChanged& change : changed) {
    if (change.joined_others) {
      if (joined) CallUserHandler([&] { joined(change.channel); });
    } else if (handler) {
      CallUserHandler([&] { handler(change.channel, change.has_subscribers); });
    }
  }
}

// ---- Sending (IO thread, except Enqueue and PostFlushes) ----

bool Server::Impl::Enqueue(Client& client, Frame frame) {
  client.queue.Push(std::move(frame));
  if (client.flush_posted) return false;
  client.flush_posted = true;
  return true;
}

void Server::Impl::PostFlushes(const std::vector<ConnectionHdl>& clients) {
  for (const ConnectionHdl& hdl : clients) {
    asio::post(io_context_, [this, hdl] { Flush(hdl); });
  }
}

void Server::Impl::Flush(const ConnectionHdl& hdl) {
  ClientPtr client;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = clients_.find(hdl);
    if (it == clients_.end()) return;
    client = it->second;
    client->flush_posted = false;
  }
  websocketpp::lib::error_code ec;
  WsServer::connection_ptr connection = server_.get_con_from_hdl(hdl, ec);
  if (ec || connection->get_state() != websocketpp::session::state::open) return;
  bool backlog = false;
  for (;;) {
    if (connection->get_buffered_amount() >= kSocketWatermarkBytes) {
      backlog = true;
      break;
    }
    std::optional<Frame> frame;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      frame = client->queue.Pop();
      if (!frame) break;
      if (frame->kind == FrameKind::kData) ++client->messages_sent;
    }
    // The copy into websocketpp's buffer happens here, without the lock, so Send() never
    // waits behind it.
    SendFrame(connection, *frame);
  }
  if (backlog) ArmRetry();
}

void Server::Impl::FlushAll() {
  std::vector<ConnectionHdl> all;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& entry : clients_) all.push_back(entry.first);
  }
  for (const ConnectionHdl& hdl : all) Flush(hdl);
}

void Server::Impl::ArmRetry() {
  if (retry_armed_ || stopping_) return;
  retry_armed_ = true;
  retry_timer_.expires_after(kRetryInterval);
  retry_timer_.async_wait([this](const asio::error_code& ec) {
    retry_armed_ = false;
    if (!ec && !stopping_) FlushAll();
  });
}

void Server::Impl::SendFrame(WsServer::connection_ptr& connection, const Frame& frame) {
  // A prepared message (our own RFC 6455 header) skips websocketpp's second copy of the
  // payload; a server's frames are never masked and this config negotiates no extensions.
  const auto opcode = frame.binary() ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text;
  auto message = std::make_shared<Message>(nullptr, opcode, frame.bytes());
  std::string& raw = message->get_raw_payload();
  raw.append(frame.head);
  if (frame.payload) raw.append(reinterpret_cast<const char*>(frame.payload->data()), frame.payload->size());
  message->set_header(protocol::EncodeWebSocketFrameHeader(!frame.binary(), raw.size()));
  message->set_prepared(true);
  connection->send(message);  // fails only for a connection already closing
}

// ---- Server ----

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() = default;
std::uint16_t Server::port() const { return impl_->port(); }
ChannelId Server::AddChannel(const ChannelInfo& channel) { return impl_->AddChannel(channel); }
void Server::RemoveChannel(ChannelId channel) { impl_->RemoveChannel(channel); }
void Server::Send(ChannelId channel, std::uint64_t log_time_ns, const std::uint8_t* data, std::size_t size) {
  if (!impl_->HasSubscribers(channel)) return;
  impl_->Send(channel, log_time_ns, std::make_shared<const std::vector<std::uint8_t>>(data, data + size));
}
void Server::Send(ChannelId channel, std::uint64_t log_time_ns,
                  std::shared_ptr<const std::vector<std::uint8_t>> payload) {
  impl_->Send(channel, log_time_ns, std::move(payload));
}
bool Server::HasSubscribers(ChannelId channel) const { return impl_->HasSubscribers(channel); }
void Server::BroadcastTime(std::uint64_t time_ns) { impl_->BroadcastTime(time_ns); }
void Server::OnSubscriberJoined(std::function<void(ChannelId)> handler) {
  impl_->OnSubscriberJoined(std::move(handler));
}

void Server::OnSubscribersChanged(std::function<void(ChannelId, bool)> handler) {
  impl_->OnSubscribersChanged(std::move(handler));
}
void Server::OnClientPublication(std::function<void(const ClientPublication&)> handler) {
  impl_->OnClientPublication(std::move(handler));
}
ServerStats Server::Stats() const { return impl_->Stats(); }

}  // namespace nextview::foxglove
