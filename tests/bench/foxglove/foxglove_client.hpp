#pragma once
/// @file
/// A Foxglove WebSocket client for bench_foxglove_bridge: connects with the subprotocol
/// foxglove.websocket.v1, subscribes to the named topics as soon as the server has advertised
/// them all, and records for every message frame its receive time, its log time and the
/// sample's header stamp. websocketpp stays inside foxglove_client.cpp, which is compiled as
/// C++17 (websocketpp 0.8.2 does not compile as C++20); this header is plain C++17.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace nextview::bench {

/// One message frame as received.
struct FoxgloveFrame {
  std::size_t topic{0};            ///< index into the topics the client was asked for
  std::uint64_t received_ns{0};    ///< system clock, when the whole frame was in
  std::uint64_t log_time_ns{0};    ///< the frame's log time: the bridge's DDS reception, system clock
  std::uint64_t stamp_ns{0};       ///< the sample's std_msgs/Header stamp (its first CDR field)
  std::uint64_t payload_bytes{0};  ///< the CDR sample, encapsulation header included
};

class FoxgloveClient {
 public:
  /// Connects to ws://127.0.0.1:`port` on a thread (and io_context) of its own.
  /// @throws std::runtime_error when the connection cannot be set up.
  FoxgloveClient(std::uint16_t port, std::vector<std::string> topics);
  /// Closes the connection and joins the thread.
  ~FoxgloveClient();
  FoxgloveClient(const FoxgloveClient&) = delete;
  FoxgloveClient& operator=(const FoxgloveClient&) = delete;

  /// Waits until every topic was advertised and the subscription was sent. @return false on
  /// timeout or when the connection failed (error() says why).
  bool WaitSubscribed(std::chrono::milliseconds timeout);
  /// The frames received so far, in order of arrival.
  std::vector<FoxgloveFrame> Frames() const;
  /// Frames that were not what a subscribed image sample should be (short, wrong opcode).
  std::uint64_t malformed() const;
  std::string error() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::bench
