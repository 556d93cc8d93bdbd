// Compiled as C++17, as the server is: websocketpp 0.8.2 does not compile as C++20.
#include "components/foxglove_bridge/ws_server.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace nextview::foxglove {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr auto kTimeout = 5s;
/// How long to wait for something that must not arrive, when no later message can prove it.
constexpr auto kQuiet = 200ms;

template <typename Predicate>
bool WaitUntil(Predicate predicate, Clock::duration timeout = kTimeout) {
  const auto deadline = Clock::now() + timeout;
  while (!predicate()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(2ms);
  }
  return true;
}

std::uint64_t ReadLittleEndian(const std::string& data, std::size_t offset, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) {
    value |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(data.at(offset + static_cast<std::size_t>(i))))
             << (8 * i);
  }
  return value;
}

std::string LittleEndian(std::uint64_t value, int bytes) {
  std::string out;
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
  return out;
}

std::vector<std::uint8_t> Payload(const std::string& text) { return {text.begin(), text.end()}; }

/// A Foxglove client on websocketpp: connects on construction, collects what it receives.
class TestClient {
 public:
  struct Received {
    bool text{false};
    std::string data;  ///< a binary message's first kKeptBytes only
    std::size_t size{0};
    Clock::time_point at;
  };
  static constexpr std::size_t kKeptBytes = 64;

  explicit TestClient(std::uint16_t port, std::vector<std::string> subprotocols = {"foxglove.websocket.v1"}) {
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_socket_init_handler([](websocketpp::connection_hdl, asio::ip::tcp::socket& socket) {
      asio::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    });
    client_.set_open_handler([this](websocketpp::connection_hdl hdl) {
      const std::lock_guard<std::mutex> lock(mutex_);
      // websocketpp's client does not record the subprotocol the server selected.
      subprotocol_ = client_.get_con_from_hdl(hdl)->get_response_header("Sec-WebSocket-Protocol");
      opened_ = true;
      changed_.notify_all();
    });
    client_.set_fail_handler([this](websocketpp::connection_hdl hdl) {
      const std::lock_guard<std::mutex> lock(mutex_);
      http_status_ = static_cast<int>(client_.get_con_from_hdl(hdl)->get_response_code());
      failed_ = true;
      changed_.notify_all();
    });
    client_.set_close_handler([this](websocketpp::connection_hdl) {
      const std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
      changed_.notify_all();
    });
    client_.set_message_handler([this](websocketpp::connection_hdl, WsClient::message_ptr message) {
      Received received;
      received.text = message->get_opcode() == websocketpp::frame::opcode::text;
      const std::string& payload = message->get_payload();
      received.size = payload.size();
      received.data = received.text ? payload : payload.substr(0, kKeptBytes);
      received.at = Clock::now();
      const std::lock_guard<std::mutex> lock(mutex_);
      inbox_.push_back(std::move(received));
      changed_.notify_all();
    });
    websocketpp::lib::error_code ec;
    const auto connection = client_.get_connection("ws://127.0.0.1:" + std::to_string(port) + "/", ec);
    if (ec) throw std::runtime_error("test client: " + ec.message());
    for (const std::string& subprotocol : subprotocols) connection->add_subprotocol(subprotocol);
    hdl_ = connection->get_handle();
    client_.connect(connection);
    thread_ = std::thread([this] { client_.run(); });
  }

  ~TestClient() {
    Close();
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait_for(lock, 1s, [this] { return closed_ || failed_; });
    }
    client_.stop();
    thread_.join();
  }

  TestClient(const TestClient&) = delete;
  TestClient& operator=(const TestClient&) = delete;

  bool WaitOpen() {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, kTimeout, [this] { return opened_ || failed_; }) && opened_;
  }
  /// The HTTP status of a refused handshake; 0 until it failed.
  int WaitFailed() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, kTimeout, [this] { return opened_ || failed_; });
    return failed_ ? http_status_ : 0;
  }
  bool WaitClosed() {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, kTimeout, [this] { return closed_; });
  }
  std::string subprotocol() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return subprotocol_;
  }

  std::optional<Received> Next(Clock::duration timeout = kTimeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_for(lock, timeout, [this] { return !inbox_.empty(); })) return std::nullopt;
    Received received = std::move(inbox_.front());
    inbox_.pop_front();
    return received;
  }
  /// The next message, which must be JSON text; a null json when none came or it was binary.
  json NextText(Clock::duration timeout = kTimeout) {
    const auto received = Next(timeout);
    if (!received) {
      ADD_FAILURE() << "no message";
      return {};
    }
    if (!received->text) {
      ADD_FAILURE() << "binary message of " << received->size << " bytes where text was expected";
      return {};
    }
    return json::parse(received->data);
  }
  std::optional<Received> NextBinary(Clock::duration timeout = kTimeout) {
    auto received = Next(timeout);
    if (received && received->text) {
      ADD_FAILURE() << "text where binary was expected: " << received->data;
      return std::nullopt;
    }
    return received;
  }
  /// Reads serverInfo and the first advertise; returns the advertise.
  json Handshake() {
    EXPECT_TRUE(WaitOpen());
    EXPECT_EQ(NextText()["op"], "serverInfo");
    const json advertise = NextText();
    EXPECT_EQ(advertise["op"], "advertise");
    return advertise;
  }

  void SendText(const std::string& text) {
    websocketpp::lib::error_code ec;
    client_.send(hdl_, text, websocketpp::frame::opcode::text, ec);
    EXPECT_FALSE(ec) << ec.message();
  }
  void SendBinary(const std::string& data) {
    websocketpp::lib::error_code ec;
    client_.send(hdl_, data, websocketpp::frame::opcode::binary, ec);
    EXPECT_FALSE(ec) << ec.message();
  }
  void Subscribe(std::uint32_t subscription, ChannelId channel) {
    SendText(json{{"op", "subscribe"}, {"subscriptions", {{{"id", subscription}, {"channelId", channel}}}}}.dump());
  }
  void Close() {
    websocketpp::lib::error_code ec;
    client_.close(hdl_, websocketpp::close::status::normal, "", ec);
  }

 private:
  using WsClient = websocketpp::client<websocketpp::config::asio_client>;

  WsClient client_;
  websocketpp::connection_hdl hdl_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Received> inbox_;
  bool opened_{false};
  bool failed_{false};
  bool closed_{false};
  int http_status_{0};
  std::string subprotocol_;
};

/// A client that completes the WebSocket handshake by hand over a socket with a tiny receive
/// buffer and then never reads, like a viewer whose network stalled.
class StalledClient {
 public:
  explicit StalledClient(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    if (fd_ < 0) throw std::runtime_error("socket failed");
    const int receive_buffer_bytes = 4096;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    timeval timeout{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
      throw std::runtime_error("connect failed");
    }
    Write(
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
    // The response header, byte by byte so nothing after it is read.
    while (response_.size() < 4 || response_.compare(response_.size() - 4, 4, "\r\n\r\n") != 0) {
      char c = 0;
      if (::recv(fd_, &c, 1, 0) != 1) throw std::runtime_error("handshake response cut short: " + response_);
      response_.push_back(c);
    }
  }
  ~StalledClient() { ::close(fd_); }
  StalledClient(const StalledClient&) = delete;
  StalledClient& operator=(const StalledClient&) = delete;

  [[nodiscard]] const std::string& response() const { return response_; }
  /// How the server names this client in ClientStats::remote.
  [[nodiscard]] std::string remote() const {
    sockaddr_in local{};
    socklen_t size = sizeof local;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size);
    return "127.0.0.1:" + std::to_string(ntohs(local.sin_port));
  }

  /// A masked text frame, as clients must send.
  void SendText(const std::string& text) {
    std::string frame;
    frame.push_back(static_cast<char>(0x81));
    if (text.size() < 126) {
      frame.push_back(static_cast<char>(0x80 | text.size()));
    } else {
      frame.push_back(static_cast<char>(0x80 | 126));
      frame.push_back(static_cast<char>((text.size() >> 8) & 0xFF));
      frame.push_back(static_cast<char>(text.size() & 0xFF));
    }
    const char mask[4] = {0x12, 0x34, 0x56, 0x78};
    frame.append(mask, 4);
    for (std::size_t i = 0; i < text.size(); ++i) frame.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
    Write(frame);
  }

 private:
  void Write(const std::string& data) {
    if (::send(fd_, data.data(), data.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(data.size())) {
      throw std::runtime_error("send failed");
    }
  }

  int fd_;
  std::string response_;
};

ServerOptions LocalOptions() {
  ServerOptions options;
  options.port = 0;
  options.name = "test server";
  return options;
}

ChannelInfo Channel(const std::string& topic, bool droppable = false) {
  ChannelInfo channel;
  channel.topic = topic;
  channel.schema_name = "std_msgs/msg/String";
  channel.schema = "string data\n";
  channel.droppable = droppable;
  return channel;
}

/// The status messages a client got: {level, message}.
struct Status {
  int level;
  std::string message;
};

Status NextStatus(TestClient& client) {
  const json status = client.NextText();
  EXPECT_EQ(status["op"], "status") << status.dump();
  if (status["op"] != "status") return {-1, ""};
  return {status["level"].get<int>(), status["message"].get<std::string>()};
}

std::uint32_t SubscriptionOf(const TestClient::Received& data) {
  return static_cast<std::uint32_t>(ReadLittleEndian(data.data, 1, 4));
}

ClientStats StatsOfOnlyClient(const Server& server) {
  const ServerStats stats = server.Stats();
  EXPECT_EQ(stats.clients.size(), 1u);
  return stats.clients.empty() ? ClientStats{} : stats.clients.front();
}

TEST(WsServer, ListensOnAnEphemeralPort) {
  const Server server(LocalOptions());
  EXPECT_NE(server.port(), 0);
}

TEST(WsServer, BindFailureNamesAddressPortAndReason) {
  const Server first(LocalOptions());
  ServerOptions options = LocalOptions();
  options.port = first.port();
  try {
    const Server second(options);
    FAIL() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    const std::string expected = "cannot listen on 127.0.0.1:" + std::to_string(first.port()) + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(expected, 0), 0u) << e.what();
    EXPECT_GT(std::string(e.what()).size(), expected.size()) << e.what();
  }
  options.address = "not an address";
  EXPECT_THROW(const Server bad(options), std::runtime_error);
}

TEST(WsServer, AcceptsBothSubprotocolNames) {
  const Server server(LocalOptions());
  for (const std::string name : {"foxglove.websocket.v1", "foxglove.sdk.v1"}) {
    TestClient client(server.port(), {"something.else", name});
    ASSERT_TRUE(client.WaitOpen()) << name;
    EXPECT_EQ(client.subprotocol(), name);
    EXPECT_EQ(client.NextText()["op"], "serverInfo") << name;
  }
}

TEST(WsServer, RefusesAHandshakeWithoutAFoxgloveSubprotocol) {
  const Server server(LocalOptions());
  TestClient client(server.port(), {"chat"});
  EXPECT_EQ(client.WaitFailed(), 400);
  EXPECT_TRUE(server.Stats().clients.empty());
}

TEST(WsServer, SendsServerInfoThenAdvertiseOfTheCurrentChannels) {
  ServerOptions options = LocalOptions();
  options.client_publish = true;
  options.time_capability = true;
  Server server(options);
  const ChannelId image = server.AddChannel(Channel("/camera/image", true));
  TestClient client(server.port());
  ASSERT_TRUE(client.WaitOpen());
  const json info = client.NextText();
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "test server");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish", "time"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"cdr"}));
  EXPECT_TRUE(info["sessionId"].is_string());
  const json advertise = client.NextText();
  EXPECT_EQ(advertise["op"], "advertise");
  ASSERT_EQ(advertise["channels"].size(), 1u);
  EXPECT_EQ(advertise["channels"][0]["id"], image);
  EXPECT_EQ(advertise["channels"][0]["topic"], "/camera/image");
  EXPECT_EQ(advertise["channels"][0]["schema"], "string data\n");
  EXPECT_EQ(advertise["channels"][0]["schemaEncoding"], "ros2msg");

  const ChannelId later = server.AddChannel(Channel("/later"));
  const json added = client.NextText();
  EXPECT_EQ(added["op"], "advertise");
  ASSERT_EQ(added["channels"].size(), 1u);
  EXPECT_EQ(added["channels"][0]["id"], later);
  EXPECT_EQ(StatsOfOnlyClient(server).remote.rfind("127.0.0.1:", 0), 0u);
}

TEST(WsServer, ServerInfoWithoutOptionalCapabilitiesListsNone) {
  const Server server(LocalOptions());
  TestClient client(server.port());
  ASSERT_TRUE(client.WaitOpen());
  EXPECT_EQ(client.NextText()["capabilities"], json::array());
}

TEST(WsServer, DeliversSamplesOfASubscriptionWithItsIdAndTimestamp) {
  // Declared before the server: its IO thread calls the handler until the server is gone.
  std::mutex mutex;
  std::vector<std::pair<ChannelId, bool>> changes;
  Server server(LocalOptions());
  server.OnSubscribersChanged([&](ChannelId channel, bool has_subscribers) {
    const std::lock_guard<std::mutex> lock(mutex);
    changes.emplace_back(channel, has_subscribers);
  });
  const ChannelId channel = server.AddChannel(Channel("/status"));
  TestClient client(server.port());
  client.Handshake();
  EXPECT_FALSE(server.HasSubscribers(channel));
  client.Subscribe(7, channel);
  ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(channel); }));
  {
    const std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(changes, (std::vector<std::pair<ChannelId, bool>>{{channel, true}}));
  }
  const std::vector<std::uint8_t> payload = Payload("\x00\x01\x00\x00hello");
  server.Send(channel, 0x0102030405060708ull, payload.data(), payload.size());
  const auto data = client.NextBinary();
  ASSERT_TRUE(data);
  ASSERT_EQ(data->size, 13 + payload.size());
  EXPECT_EQ(data->data[0], '\x01');
  EXPECT_EQ(SubscriptionOf(*data), 7u);
  EXPECT_EQ(ReadLittleEndian(data->data, 5, 8), 0x0102030405060708ull);
  EXPECT_EQ(data->data.substr(13), std::string(payload.begin(), payload.end()));
  EXPECT_TRUE(WaitUntil([&] { return StatsOfOnlyClient(server).messages_sent == 1; }));
}

TEST(WsServer, SharedPayloadsReachEverySubscriber) {
  Server server(LocalOptions());
  const ChannelId channel = server.AddChannel(Channel("/plan"));
  TestClient first(server.port());
  TestClient second(server.port());
  first.Handshake();
  second.Handshake();
  first.Subscribe(1, channel);
  second.Subscribe(2, channel);
  ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(channel); }));
  // The second subscription may still be in flight; a sample sent once both are in reaches both.
  ASSERT_TRUE(WaitUntil([&] {
    server.Send(channel, 1, std::make_shared<const std::vector<std::uint8_t>>(Payload("probe")));
    return server.Stats().clients.size() == 2 && server.Stats().clients[0].messages_sent > 0 &&
           server.Stats().clients[1].messages_sent > 0;
  }));
  const auto big = std::make_shared<const std::vector<std::uint8_t>>(300'000, std::uint8_t{0xAB});
  server.Send(channel, 42, big);
  for (TestClient* client : {&first, &second}) {
    for (;;) {
      const auto data = client->NextBinary();
      ASSERT_TRUE(data);
      if (data->size == 5 + 13) continue;  // probes
      EXPECT_EQ(data->size, 13 + big->size());
      EXPECT_EQ(ReadLittleEndian(data->data, 5, 8), 42u);
      EXPECT_EQ(static_cast<std::uint8_t>(data->data[20]), 0xAB);
      break;
    }
  }
}

TEST(WsServer, UnsubscribeStopsTheSamplesOfThatSubscription) {
  std::atomic<int> ended{0};
  Server server(LocalOptions());
  server.OnSubscribersChanged([&](ChannelId, bool has_subscribers) { ended += has_subscribers ? 0 : 1; });
  const ChannelId a = server.AddChannel(Channel("/a"));
  const ChannelId b = server.AddChannel(Channel("/b"));
  TestClient client(server.port());
  client.Handshake();
  client.Subscribe(1, a);
  client.Subscribe(2, b);
  ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(a) && server.HasSubscribers(b); }));
  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[1]})");
  ASSERT_TRUE(WaitUntil([&] { return !server.HasSubscribers(a); }));
  EXPECT_EQ(ended, 1);
  const std::vector<std::uint8_t> payload = Payload("x");
  server.Send(a, 1, payload.data(), payload.size());
  server.Send(b, 2, payload.data(), payload.size());
  // Frames reach a client in the order they were sent: the first is b's.
  const auto data = client.NextBinary();
  ASSERT_TRUE(data);
  EXPECT_EQ(SubscriptionOf(*data), 2u);
  EXPECT_FALSE(client.Next(kQuiet));
}

TEST(WsServer, RemoveChannelUnadvertisesAndEndsItsSubscriptions) {
  Server server(LocalOptions());
  const ChannelId a = server.AddChannel(Channel("/a"));
  const ChannelId b = server.AddChannel(Channel("/b"));
  TestClient client(server.port());
  client.Handshake();
  client.Subscribe(1, a);
  client.Subscribe(2, b);
  ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(a) && server.HasSubscribers(b); }));
  server.RemoveChannel(a);
  EXPECT_FALSE(server.HasSubscribers(a));
  const json unadvertise = client.NextText();
  EXPECT_EQ(unadvertise["op"], "unadvertise");
  EXPECT_EQ(unadvertise["channelIds"], json::array({a}));
  const std::vector<std::uint8_t> payload = Payload("x");
  server.Send(a, 1, payload.data(), payload.size());
  server.Send(b, 2, payload.data(), payload.size());
  const auto data = client.NextBinary();
  ASSERT_TRUE(data);
  EXPECT_EQ(SubscriptionOf(*data), 2u);
  server.RemoveChannel(a);  // unknown now: ignored
  client.Subscribe(3, a);
  EXPECT_EQ(NextStatus(client).level, 2);
}

TEST(WsServer, DisconnectEndsTheClientsSubscriptions) {
  // Declared before the server: its IO thread calls the handler until the server is gone.
  std::mutex mutex;
  std::vector<std::pair<ChannelId, bool>> changes;
  Server server(LocalOptions());
  server.OnSubscribersChanged([&](ChannelId channel, bool has_subscribers) {
    const std::lock_guard<std::mutex> lock(mutex);
    changes.emplace_back(channel, has_subscribers);
  });
  const ChannelId channel = server.AddChannel(Channel("/a"));
  {
    TestClient client(server.port());
    client.Handshake();
    client.Subscribe(1, channel);
    ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(channel); }));
  }
  ASSERT_TRUE(WaitUntil([&] { return !server.HasSubscribers(channel); }));
  ASSERT_TRUE(WaitUntil([&] { return server.Stats().clients.empty(); }));
  const std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(changes, (std::vector<std::pair<ChannelId, bool>>{{channel, true}, {channel, false}}));
  EXPECT_EQ(server.Stats().clients_connected_total, 1u);
}

TEST(WsServer, MalformedRequestsGetAnErrorStatusOnlyToTheirClient) {
  Server server(LocalOptions());
  const ChannelId channel = server.AddChannel(Channel("/status"));
  TestClient bad(server.port());
  TestClient good(server.port());
  bad.Handshake();
  good.Handshake();
  good.Subscribe(9, channel);
  bad.Subscribe(1, channel);
  ASSERT_TRUE(WaitUntil([&] { return server.HasSubscribers(channel); }));

  struct Case {
    bool text;
    std::string data;
    int level;
    std::string mentions;
  };
  const std::vector<Case> cases = {
      {true, "{not json", 2, "invalid JSON"},
      {true, R"({"op":"dance"})", 2, "dance"},
      {true, R"({"op":"getParameters","parameterNames":[]})", 1, "parameters"},
      {true, R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":999}]})", 2, "channel 999"},
      {true, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":)" + std::to_string(channel) + "}]}", 2,
       "subscription 1"},
      {true, R"({"op":"unsubscribe","subscriptionIds":[77]})", 2, "subscription 77"},
      {true, R"({"op":"advertise","channels":[{"id":1,"topic":"/x","encoding":"cdr","schemaName":"x"}]})", 2,
       "clientPublish"},
      {true, R"({"op":"unadvertise","channelIds":[1]})", 2, "clientPublish"},
      {false, std::string("\x01\x02", 2), 2, "2 bytes"},
      {false, std::string("\x09\x00\x00\x00\x00", 5), 2, "0x09"},
      {false, std::string(1, '\x01') + LittleEndian(1, 4) + "data", 2, "clientPublish"},
  };
  std::uint64_t sent = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    if (c.text) {
      bad.SendText(c.data);
    } else {
      bad.SendBinary(c.data);
    }
    const Status status = NextStatus(bad);
    EXPECT_EQ(status.level, c.level) << "case " << i << ": " << status.message;
    EXPECT_NE(status.message.find(c.mentions), std::string::npos) << "case " << i << ": " << status.message;

    // The other client keeps receiving, and nothing else.
    const std::vector<std::uint8_t> payload = Payload("still here");
    server.Send(channel, ++sent, payload.data(), payload.size());
    const auto data = good.NextBinary();
    ASSERT_TRUE(data) << "case " << i;
    EXPECT_EQ(SubscriptionOf(*data), 9u);
    EXPECT_EQ(ReadLittleEndian(data->data, 5, 8), sent);
    // So does the offender: its subscription 1 is untouched.
    const auto own = bad.NextBinary();
    ASSERT_TRUE(own) << "case " << i;
    EXPECT_EQ(SubscriptionOf(*own), 1u);
  }
  EXPECT_FALSE(good.Next(kQuiet));

  const ServerStats stats = server.Stats();
  EXPECT_EQ(stats.protocol_errors_total, cases.size());
  ASSERT_EQ(stats.clients.size(), 2u);
  std::vector<std::uint64_t> errors = {stats.clients[0].protocol_errors, stats.clients[1].protocol_errors};
  std::sort(errors.begin(), errors.end());
  EXPECT_EQ(errors, (std::vector<std::uint64_t>{0, cases.size()}));
}

TEST(WsServer, ClientPublicationsReachTheHandler) {
  ServerOptions options = LocalOptions();
  options.client_publish = true;
  std::mutex mutex;
  std::vector<ClientPublication> publications;
  Server server(options);
  server.OnClientPublication([&](const ClientPublication& publication) {
    const std::lock_guard<std::mutex> lock(mutex);
    publications.push_back(publication);
  });
  TestClient client(server.port());
  client.Handshake();
  client.SendText(
      R"({"op":"advertise","channels":[{"id":5,"topic":"/goal","encoding":"cdr","schemaName":"geometry_msgs/msg/PoseStamped"}]})");
  client.SendBinary(std::string(1, '\x01') + LittleEndian(5, 4) + "pose");
  ASSERT_TRUE(WaitUntil([&] {
    const std::lock_guard<std::mutex> lock(mutex);
    return !publications.empty();
  }));
  {
    const std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(publications[0].topic, "/goal");
    EXPECT_EQ(publications[0].encoding, "cdr");
    EXPECT_EQ(publications[0].schema_name, "geometry_msgs/msg/PoseStamped");
    EXPECT_EQ(publications[0].payload, Payload("pose"));
  }
  client.SendText(R"({"op":"advertise","channels":[{"id":5,"topic":"/goal","encoding":"cdr","schemaName":"x"}]})");
  EXPECT_NE(NextStatus(client).message.find("already advertised"), std::string::npos);
  client.SendBinary(std::string(1, '\x01') + LittleEndian(6, 4) + "pose");
  EXPECT_NE(NextStatus(client).message.find("channel 6"), std::string::npos);
  client.SendText(R"({"op":"unadvertise","channelIds":[5]})");
  client.SendBinary(std::string(1, '\x01') + LittleEndian(5, 4) + "pose");
  EXPECT_NE(NextStatus(client).message.find("channel 5"), std::string::npos);
  EXPECT_EQ(StatsOfOnlyClient(server).protocol_errors, 3u);
  const std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(publications.size(), 1u);
}

TEST(WsServer, BroadcastsTimeOnlyWithTheTimeCapability) {
  ServerOptions options = LocalOptions();
  options.time_capability = true;
  Server with_time(options);
  Server without_time(LocalOptions());
  TestClient a(with_time.port());
  TestClient b(without_time.port());
  a.Handshake();
  b.Handshake();
  ASSERT_TRUE(WaitUntil([&] { return with_time.Stats().clients.size() == 1; }));
  ASSERT_TRUE(WaitUntil([&] { return without_time.Stats().clients.size() == 1; }));
  with_time.BroadcastTime(0x1122334455667788ull);
  without_time.BroadcastTime(5);
  const auto time = a.NextBinary();
  ASSERT_TRUE(time);
  ASSERT_EQ(time->size, 9u);
  EXPECT_EQ(time->data[0], '\x02');
  EXPECT_EQ(ReadLittleEndian(time->data, 1, 8), 0x1122334455667788ull);
  EXPECT_FALSE(b.Next(kQuiet));
}

/// A stalled viewer of the images must cost only itself: the other client's small reliable
/// samples keep arriving promptly, Send() stays quick, the stalled client's queue stays within
/// its cap and its drops are counted, and the server still shuts down promptly.
TEST(WsServer, StalledClientLosesItsOwnImagesAndNobodyElseWaits) {
  constexpr std::size_t kLimitBytes = 4u << 20;
  constexpr std::size_t kImageBytes = 1u << 20;
  constexpr int kFrames = 60;
  constexpr auto kFramePeriod = 40ms;
  ServerOptions options = LocalOptions();
  options.send_buffer_limit_bytes = kLimitBytes;
  auto server = std::make_unique<Server>(options);
  const ChannelId image = server->AddChannel(Channel("/camera/image", true));
  const ChannelId status = server->AddChannel(Channel("/status"));

  StalledClient stalled(server->port());
  ASSERT_NE(stalled.response().find(" 101 "), std::string::npos) << stalled.response();
  stalled.SendText(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", image}}}}}.dump());
  ASSERT_TRUE(WaitUntil([&] { return server->HasSubscribers(image); }));

  TestClient viewer(server->port());
  viewer.Handshake();
  viewer.SendText(json{{"op", "subscribe"},
                       {"subscriptions", {{{"id", 10}, {"channelId", image}}, {{"id", 11}, {"channelId", status}}}}}
                      .dump());
  ASSERT_TRUE(WaitUntil([&] { return server->HasSubscribers(status); }));

  Clock::duration send_total{0};
  Clock::duration send_max{0};
  std::vector<Clock::time_point> status_sent;
  for (int i = 0; i < kFrames; ++i) {
    auto pixels = std::make_shared<std::vector<std::uint8_t>>(kImageBytes, static_cast<std::uint8_t>(i));
    const std::string sequence = LittleEndian(static_cast<std::uint64_t>(i), 4);
    const auto start = Clock::now();
    server->Send(image, static_cast<std::uint64_t>(i), std::move(pixels));
    server->Send(status, static_cast<std::uint64_t>(i), reinterpret_cast<const std::uint8_t*>(sequence.data()),
                 sequence.size());
    const auto took = Clock::now() - start;
    status_sent.push_back(start);
    send_total += took;
    send_max = std::max(send_max, took);
    std::this_thread::sleep_for(kFramePeriod);
  }

  // Every status sample reaches the viewer, none later than a second after it was sent.
  std::vector<Clock::duration> latency(kFrames, Clock::duration::max());
  int status_received = 0;
  int images_received = 0;
  while (status_received < kFrames) {
    const auto data = viewer.NextBinary();
    ASSERT_TRUE(data) << "status samples received: " << status_received;
    if (SubscriptionOf(*data) == 10) {
      ++images_received;
      continue;
    }
    ASSERT_EQ(SubscriptionOf(*data), 11u);
    const auto sequence = static_cast<std::size_t>(ReadLittleEndian(data->data, 13, 4));
    ASSERT_LT(sequence, latency.size());
    latency[sequence] = data->at - status_sent[sequence];
    ++status_received;
  }
  const auto worst = *std::max_element(latency.begin(), latency.end());
  // Generous bounds for a loaded 2-core machine: what they catch is waiting on the stalled client
  // (which would last until the test ends), not speed.
  EXPECT_LT(worst, 3s) << std::chrono::duration_cast<std::chrono::milliseconds>(worst).count() << " ms";
  EXPECT_GT(images_received, 0);
  EXPECT_LT(send_total, 3s) << std::chrono::duration_cast<std::chrono::milliseconds>(send_total).count() << " ms";
  EXPECT_LT(send_max, 1s) << std::chrono::duration_cast<std::chrono::milliseconds>(send_max).count() << " ms";

  const ServerStats stats = server->Stats();
  ASSERT_EQ(stats.clients.size(), 2u);
  const auto stalled_stats = std::find_if(stats.clients.begin(), stats.clients.end(),
                                          [&](const ClientStats& client) { return client.remote == stalled.remote(); });
  ASSERT_NE(stalled_stats, stats.clients.end()) << stalled.remote();
  const auto image_drops = [](const std::map<std::string, std::uint64_t>& dropped) {
    const auto it = dropped.find("/camera/image");
    return it == dropped.end() ? std::uint64_t{0} : it->second;
  };
  const std::uint64_t stalled_drops = image_drops(stalled_stats->dropped_by_topic);
  // The kernel and the socket layer hold at most a few samples; the queue holds four.
  EXPECT_GT(stalled_drops, static_cast<std::uint64_t>(kFrames / 2));
  EXPECT_LE(stalled_stats->bytes_queued_peak, 2 * kLimitBytes);
  EXPECT_GT(stalled_stats->bytes_queued, 0u);
  EXPECT_EQ(image_drops(stats.dropped_by_topic),
            image_drops(stats.clients[0].dropped_by_topic) + image_drops(stats.clients[1].dropped_by_topic));

  const auto shutdown_start = Clock::now();
  server.reset();
  const auto shutdown = Clock::now() - shutdown_start;
  EXPECT_LT(shutdown, 1500ms) << std::chrono::duration_cast<std::chrono::milliseconds>(shutdown).count() << " ms";
  EXPECT_TRUE(viewer.WaitClosed());
}

}  // namespace
}  // namespace nextview::foxglove
