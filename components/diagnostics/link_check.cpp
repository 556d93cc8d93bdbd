#include "components/diagnostics/link_check.hpp"

#include <algorithm>
#include <chrono>

namespace nextview::diagnostics {

LatencySummary Summarize(std::vector<double> one_way_ms, std::size_t sent) {
  LatencySummary summary;
  summary.sent = sent;
  summary.received = one_way_ms.size();
  if (one_way_ms.empty()) return summary;
  std::sort(one_way_ms.begin(), one_way_ms.end());
  const auto at = [&](double q) {
    return one_way_ms[static_cast<std::size_t>(q * static_cast<double>(one_way_ms.size() - 1))];
  };
  summary.median_ms = at(0.5);
  summary.p90_ms = at(0.9);
  summary.max_ms = one_way_ms.back();
  return summary;
}

Echo::Echo(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::Load<Config>(context.config_root, name)),
      pings_(participant(), config_.ping_topic, dds::Qos::Default().KeepLast(2)),
      pongs_(participant(), config_.pong_topic, dds::Qos::Default().KeepLast(2)),
      echoed_(status().Counter("echoed")) {
  WatchDecoding(pings_, config_.ping_topic);
  loop().OnData(pings_, [this] {
    pings_.TakeAll([this](const sensor_msgs::msg::Image& ping, const auto&) {
      pongs_.Write(ping);
      echoed_.fetch_add(1);
    });
  });
}

Ping::Ping(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::Load<Config>(context.config_root, name)),
      pings_(participant(), config_.ping_topic, dds::Qos::Default().KeepLast(2)),
      pongs_(participant(), config_.pong_topic, dds::Qos::Default().KeepLast(2)) {
  WatchDecoding(pongs_, config_.pong_topic);
}

void Ping::Run() {
  using Clock = std::chrono::steady_clock;
  if (!pings_.WaitForMatched(static_cast<std::size_t>(config_.readers),
                             std::chrono::milliseconds(config_.wait_for_echo_ms)) ||
      !pongs_.WaitForMatched(1, std::chrono::milliseconds(config_.wait_for_echo_ms))) {
    throw std::runtime_error("no echo component answered on " + config_.ping_topic + " within " +
                             std::to_string(config_.wait_for_echo_ms) + " ms");
  }
  sensor_msgs::msg::Image ping;
  ping.encoding("rgb8");
  ping.height(1);
  ping.width(static_cast<std::uint32_t>(config_.payload_bytes / 3));
  ping.step(ping.width() * 3);
  ping.data().assign(static_cast<std::size_t>(config_.payload_bytes), 0x5a);
  auto& lost = status().Counter("lost");
  auto last_report = Clock::now();
  sensor_msgs::msg::Image pong;
  while (!stop_ && (config_.count == 0 || sent_ < static_cast<std::size_t>(config_.count))) {
    ping.header().frame_id(std::to_string(sent_));  // the sequence number travels in the frame id
    const auto sent_at = Clock::now();
    pings_.Write(ping);
    ++sent_;
    // A reader the writer has matched may not have matched the writer yet, and drops what
    // comes before; the resend it then asks for finds the first pings gone from the keep-last-2
    // history (a recorder missed pings 0-3 so). The first ping waits until every reader has it
    // (its time, which includes that wait, is not counted in the latency figures).
    const bool first = sent_ == 1;
    if (first) pings_.WaitForAcknowledgments(std::chrono::milliseconds(config_.wait_for_echo_ms));
    bool answered = false;
    while (!answered && !stop_ && Clock::now() - sent_at < std::chrono::milliseconds(config_.timeout_ms)) {
      if (pongs_.WaitTakeOne(pong, std::chrono::milliseconds(50))) {
        if (pong.header().frame_id() != ping.header().frame_id()) continue;  // a late echo of a lost ping
        if (first)
          first_answered_ = true;
        else
          one_way_ms_.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent_at).count() / 2);
        answered = true;
      }
    }
    if (!answered && !stop_) lost.fetch_add(1);
    // Every reader (a recorder, too) has this ping before the next one may push it out of the
    // keep-last-2 history: a reader slower than the echo, on a loaded machine, lost pings so
    // (a recorder had 89 of 100). After the echo, so the latency figures do not include it.
    if (!first && !stop_) pings_.WaitForAcknowledgments(std::chrono::milliseconds(config_.timeout_ms));
    if (Clock::now() - last_report > std::chrono::seconds(1)) {
      const auto s = summary();
      log().info("{} pings of {} bytes: one-way median {:.3f} ms, p90 {:.3f} ms, {} lost", s.sent,
                 config_.payload_bytes, s.median_ms, s.p90_ms, s.sent - s.received);
      last_report = Clock::now();
    }
  }
}

}  // namespace nextview::diagnostics
