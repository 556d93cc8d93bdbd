// Compiled as C++17: websocketpp 0.8.2 does not compile as C++20.
#include "tests/bench/foxglove/foxglove_client.hpp"

#include <nlohmann/json.hpp>

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

namespace nextview::bench {
namespace {

using nlohmann::json;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

/// Message data: opcode 0x01, subscription id (u32), log time (u64), then the payload.
constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;
/// CDR: a 4-byte encapsulation header, then std_msgs/Header's stamp (int32 sec, uint32 nanosec).
constexpr std::size_t kStampOffset = kMessageDataHeaderBytes + 4;
constexpr std::size_t kFramesReserved = 4096;

std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

std::uint64_t Read(const std::string& data, std::size_t offset, int bytes, bool little_endian) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) {
    const auto byte = static_cast<std::uint8_t>(data[offset + static_cast<std::size_t>(i)]);
    value |= static_cast<std::uint64_t>(byte) << (8 * (little_endian ? i : bytes - 1 - i));
  }
  return value;
}

}  // namespace

class FoxgloveClient::Impl {
 public:
  Impl(std::uint16_t port, std::vector<std::string> topics) : topics_(std::move(topics)), channel_ids_(topics_.size()) {
    frames_.reserve(kFramesReserved);
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_socket_init_handler([](websocketpp::connection_hdl, asio::ip::tcp::socket& socket) {
      asio::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    client_.set_fail_handler([this](websocketpp::connection_hdl hdl) {
      const std::lock_guard<std::mutex> lock(mutex_);
      error_ = "connection failed: " + client_.get_con_from_hdl(hdl)->get_ec().message();
      changed_.notify_all();
    });
    client_.set_close_handler([this](websocketpp::connection_hdl) {
      const std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
      changed_.notify_all();
    });
    client_.set_message_handler([this](websocketpp::connection_hdl hdl, WsClient::message_ptr message) {
      const std::uint64_t received_ns = NowNs();
      const std::string& payload = message->get_payload();
      if (message->get_opcode() == websocketpp::frame::opcode::text) {
        OnText(hdl, payload);
      } else {
        OnBinary(payload, received_ns);
      }
    });
    websocketpp::lib::error_code ec;
    const auto connection = client_.get_connection("ws://127.0.0.1:" + std::to_string(port) + "/", ec);
    if (ec) throw std::runtime_error("foxglove client: " + ec.message());
    connection->add_subprotocol("foxglove.websocket.v1");
    hdl_ = connection->get_handle();
    client_.connect(connection);
    thread_ = std::thread([this] { client_.run(); });
  }

  ~Impl() {
    websocketpp::lib::error_code ec;
    client_.close(hdl_, websocketpp::close::status::normal, "", ec);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait_for(lock, std::chrono::seconds(1), [this] { return closed_ || !error_.empty(); });
    }
    client_.stop();
    thread_.join();
  }

  bool WaitSubscribed(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [this] { return subscribed_ || !error_.empty(); }) && subscribed_;
  }
  std::vector<FoxgloveFrame> Frames() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return frames_;
  }
  std::uint64_t malformed() const { return malformed_.load(); }
  std::string error() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  /// advertise: notes the channels of our topics; once all are known, subscribes to them
  /// with subscription id = topic index + 1.
  void OnText(websocketpp::connection_hdl hdl, const std::string& text) {
    const json message = json::parse(text, nullptr, false);
    if (message.is_discarded() || message.value("op", "") != "advertise" || subscribed_) return;
    for (const auto& channel : message.value("channels", json::array())) {
      const auto it = std::find(topics_.begin(), topics_.end(), channel.value("topic", ""));
      if (it != topics_.end()) channel_ids_[static_cast<std::size_t>(it - topics_.begin())] = channel.value("id", 0u);
    }
    if (!std::all_of(channel_ids_.begin(), channel_ids_.end(), [](const auto& id) { return id.has_value(); })) return;
    json subscriptions = json::array();
    for (std::size_t i = 0; i < topics_.size(); ++i)
      subscriptions.push_back({{"id", i + 1}, {"channelId", *channel_ids_[i]}});
    websocketpp::lib::error_code ec;
    client_.send(hdl, json{{"op", "subscribe"}, {"subscriptions", subscriptions}}.dump(),
                 websocketpp::frame::opcode::text, ec);
    const std::lock_guard<std::mutex> lock(mutex_);
    if (ec) {
      error_ = "subscribe: " + ec.message();
    } else {
      subscribed_ = true;
    }
    changed_.notify_all();
  }

  void OnBinary(const std::string& data, std::uint64_t received_ns) {
    if (data.size() < kStampOffset + 8 || static_cast<std::uint8_t>(data[0]) != 0x01) {
      malformed_.fetch_add(1);
      return;
    }
    const std::uint64_t subscription = Read(data, 1, 4, true);
    if (subscription < 1 || subscription > topics_.size()) {
      malformed_.fetch_add(1);
      return;
    }
    // Encapsulation 0x00 0x01: CDR little-endian; 0x00 0x00: big-endian.
    const bool little_endian = (static_cast<std::uint8_t>(data[kMessageDataHeaderBytes + 1]) & 1u) != 0;
    FoxgloveFrame frame;
    frame.topic = static_cast<std::size_t>(subscription - 1);
    frame.received_ns = received_ns;
    frame.log_time_ns = Read(data, 5, 8, true);
    frame.stamp_ns =
        Read(data, kStampOffset, 4, little_endian) * 1'000'000'000ull + Read(data, kStampOffset + 4, 4, little_endian);
    frame.payload_bytes = data.size() - kMessageDataHeaderBytes;
    const std::lock_guard<std::mutex> lock(mutex_);
    frames_.push_back(frame);
  }

  std::vector<std::string> topics_;
  /// Written on the client thread only.
  std::vector<std::optional<std::uint32_t>> channel_ids_;
  WsClient client_;
  websocketpp::connection_hdl hdl_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<FoxgloveFrame> frames_;
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<bool> subscribed_{false};
  bool closed_{false};
  std::string error_;
};

FoxgloveClient::FoxgloveClient(std::uint16_t port, std::vector<std::string> topics)
    : impl_(std::make_unique<Impl>(port, std::move(topics))) {}
FoxgloveClient::~FoxgloveClient() = default;
bool FoxgloveClient::WaitSubscribed(std::chrono::milliseconds timeout) { return impl_->WaitSubscribed(timeout); }
std::vector<FoxgloveFrame> FoxgloveClient::Frames() const { return impl_->Frames(); }
std::uint64_t FoxgloveClient::malformed() const { return impl_->malformed(); }
std::string FoxgloveClient::error() const { return impl_->error(); }

}  // namespace nextview::bench
