#pragma once
/// @file
/// Link check: `ping` sends sensor_msgs/Image samples of a chosen size on nextview/ping and
/// times the round trip through `echo`, which sends each one back on nextview/pong. It shows
/// that components in different processes (or hosts) reach each other and how fast, with the
/// same message type and size as the camera's stereo pair.

#include "common/component/component.hpp"

#include "sensor_msgs/msg/Image.h"

#include <cstdint>
#include <vector>

namespace nextview::diagnostics {

/// One-way latency figures from round trips (one-way = round trip / 2), milliseconds.
struct LatencySummary {
  std::size_t sent = 0;
  std::size_t received = 0;
  double median_ms = 0;
  double p90_ms = 0;
  double max_ms = 0;
};
/// Summarises one-way latencies (ms) of `received` of `sent` pings.
LatencySummary Summarize(std::vector<double> one_way_ms, std::size_t sent);

class Echo final : public component::Component {
 public:
  struct Config {
    std::string ping_topic{"nextview/ping"};
    std::string pong_topic{"nextview/pong"};
    template <class V>
    void Visit(V& v) {
      v("ping_topic", ping_topic, "topic the pings arrive on");
      v("pong_topic", pong_topic, "topic each ping is sent back on");
    }
  };
  Echo(const std::string& name, component::Context& context);

 private:
  Config config_;
  dds::Reader<sensor_msgs::msg::Image> pings_;
  dds::Writer<sensor_msgs::msg::Image> pongs_;
  std::atomic<std::uint64_t>& echoed_;
};

class Ping final : public component::Component {
 public:
  struct Config {
    std::string ping_topic{"nextview/ping"};
    std::string pong_topic{"nextview/pong"};
    int payload_bytes{1843200};  // a 640x480 RGB stereo pair
    int count{0};
    int timeout_ms{1000};
    int wait_for_echo_ms{10000};
    int readers{1};
    template <class V>
    void Visit(V& v) {
      v("ping_topic", ping_topic, "topic pings are sent on");
      v("pong_topic", pong_topic, "topic the echoes come back on");
      v("payload_bytes", payload_bytes, "image data bytes per ping", config::Range<int>{0, 64 << 20});
      v("count", count, "pings to send, then stop; 0: until stopped", config::Range<int>{0, 100'000'000});
      v("timeout_ms", timeout_ms, "a ping without echo after this long counts as lost", config::Range<int>{1, 60'000});
      v("wait_for_echo_ms", wait_for_echo_ms, "how long to wait for an echo component to appear",
        config::Range<int>{0, 600'000});
      v("readers", readers, "readers of the ping topic to wait for before starting (echo, recorders, ...)",
        config::Range<int>{1, 1000});
    }
  };
  Ping(const std::string& name, component::Context& context);
  void Run() override;
  void Stop() override { stop_ = true; }
  /// Figures of the pings so far (after Run() returns: of the whole run).
  LatencySummary summary() const {
    LatencySummary s = Summarize(one_way_ms_, sent_);
    s.received += first_answered_ ? 1 : 0;
    return s;
  }

 private:
  Config config_;
  dds::Writer<sensor_msgs::msg::Image> pings_;
  dds::Reader<sensor_msgs::msg::Image> pongs_;
  std::atomic<bool> stop_{false};
  std::vector<double> one_way_ms_;  ///< of the answered pings but the first
  bool first_answered_ = false;
  std::size_t sent_ = 0;
};

}  // namespace nextview::diagnostics
