// The live view's cost: a 640x480 rgb8 stereo pair (camera/left/image_raw and
// camera/right/image_raw, the camera's topics and QoS) published at 30 Hz, watched through the
// real FoxgloveBridge component by K websocketpp clients (foxglove.websocket.v1) and, in the
// same run, read by a plain dds::Reader beside it. All in one process, each part on its own
// participant and thread(s); each K gets a fresh bridge (its own port, its own tap).
// Per image frame, on the system clock:
//   bridge latency = the client's receive time - the frame's log time (the bridge's DDS reception)
//   end to end     = the client's receive time - the image's header stamp (its publish time)
//   plain DDS      = the dds::Reader's take time - the header stamp
// and the rate each client got. Drops are the bridge's own counters (its status gauges
// dropped.<topic>, every client's together).
// Usage: bench_foxglove_bridge [--seconds N] [--clients K,K,...] [--domain ID] [--best-effort] [--log LEVEL]
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/component/component.hpp"
#include "common/dds/endpoint.hpp"
#include "common/dds/waitset_loop.hpp"
#include "common/log/log.hpp"
#include "components/foxglove_bridge/bridge.hpp"
#include "nextview_msgs/msg/ComponentStatus.h"
#include "sensor_msgs/msg/Image.h"
#include "tests/bench/foxglove/foxglove_client.hpp"

namespace {

using namespace std::chrono_literals;
using nextview::bench::FoxgloveClient;
using nextview::bench::FoxgloveFrame;
using sensor_msgs::msg::Image;

constexpr int kDefaultDomain = 71;
constexpr int kDefaultSeconds = 10;
constexpr int kMaxClients = 16;
constexpr std::uint32_t kWidth = 640, kHeight = 480;
constexpr int kRateHz = 30;
/// Published before each measured window and not kept: discovery settles, buffers grow.
constexpr int kWarmupFrames = kRateHz;
/// After the last publication: the frames still on their way arrive, and the bridge's drop
/// gauges (refreshed about once a second) catch up.
constexpr auto kDrain = 1500ms;
constexpr auto kSetupTimeout = 20s;
/// A client connects to a bridge that has run for this long. A reader the bridge's tap created
/// within a few hundred ms of its participant has been seen never to match the writer of one of
/// the two topics (Fast DDS 2.9.1; the other topic matched, minutes of waiting did not help; about
/// 1 bridge in 8 here); after 3 s it has not happened in 24 bridges. Should it happen, a bridge
/// whose clients are not subscribed or whose readers are not matched in kMatchTimeout is replaced,
/// up to kSetupAttempts times, and the table says so.
constexpr auto kSettle = 3s;
constexpr std::chrono::milliseconds kMatchTimeout = 10s;
constexpr int kSetupAttempts = 3;
const std::vector<std::string> kTopics = {"camera/left/image_raw", "camera/right/image_raw"};

std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

std::uint64_t StampNs(const Image& image) {
  return static_cast<std::uint64_t>(image.header().stamp().sec()) * 1'000'000'000ull + image.header().stamp().nanosec();
}

void Stamp(Image& image, std::uint64_t ns) {
  image.header().stamp().sec(static_cast<std::int32_t>(ns / 1'000'000'000ull));
  image.header().stamp().nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000ull));
}

/// A 640x480 rgb8 image of a gradient, as the camera sends (the bridge does not look inside).
Image MakeImage(const std::string& frame_id, std::uint8_t offset) {
  Image image;
  image.header().frame_id(frame_id);
  image.height(kHeight);
  image.width(kWidth);
  image.encoding("rgb8");
  image.step(kWidth * 3);
  image.data().resize(std::size_t{kWidth} * kHeight * 3);
  for (std::size_t i = 0; i < image.data().size(); ++i)
    image.data()[i] = static_cast<std::uint8_t>((i / 3 % kWidth) / 3 + (i / 3 / kWidth) / 2 + offset);
  return image;
}

nextview::dds::DdsConfig DomainConfig(int domain) {
  nextview::dds::DdsConfig config;
  config.domain_id = domain;
  return config;
}

struct Args {
  int seconds{kDefaultSeconds};
  std::vector<int> clients{1, 3};
  int domain{kDefaultDomain};
  bool best_effort{false};
  std::string log_level{"warn"};
};

std::optional<Args> ParseArgs(int argc, char** argv) {
  Args args;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--seconds" && i + 1 < argc) {
        args.seconds = std::stoi(argv[++i]);
        if (args.seconds < 1) return std::nullopt;
      } else if (arg == "--clients" && i + 1 < argc) {
        args.clients.clear();
        std::stringstream list(argv[++i]);
        for (std::string item; std::getline(list, item, ',');) {
          const int k = std::stoi(item);
          if (k < 1 || k > kMaxClients) return std::nullopt;
          args.clients.push_back(k);
        }
        if (args.clients.empty()) return std::nullopt;
      } else if (arg == "--domain" && i + 1 < argc) {
        args.domain = std::stoi(argv[++i]);
        if (args.domain < 0 || args.domain > 232) return std::nullopt;
      } else if (arg == "--log" && i + 1 < argc) {
        args.log_level = argv[++i];
      } else if (arg == "--best-effort") {
        args.best_effort = true;
      } else {
        return std::nullopt;
      }
    }
  } catch (const std::exception&) {
    return std::nullopt;
  }
  return args;
}

/// The camera's side: one writer per image topic on a participant of its own.
class Publisher {
 public:
  Publisher(int domain, const nextview::dds::Qos& qos)
      : participant_(DomainConfig(domain), "bench_camera"),
        left_(participant_, kTopics[0], qos),
        right_(participant_, kTopics[1], qos),
        images_{MakeImage("camera_left_optical", 0), MakeImage("camera_right_optical", 7)} {}

  /// Waits until each writer has `n` readers.
  bool WaitForMatched(std::size_t n, std::chrono::milliseconds timeout) {
    return left_.WaitForMatched(n, timeout) && right_.WaitForMatched(n, timeout);
  }
  /// How many readers each writer has.
  [[nodiscard]] std::string Matched() const {
    return fmt::format("{} has {} readers, {} {}", kTopics[0], left_.Matched(), kTopics[1], right_.Matched());
  }

  /// The measured window: stamps in [begin_ns, end_ns) are kept.
  struct Window {
    std::uint64_t begin_ns{0}, end_ns{0};
    int frames{0};  ///< published per topic in the window
    [[nodiscard]] double seconds() const { return static_cast<double>(end_ns - begin_ns) / 1e9; }
    [[nodiscard]] bool Contains(std::uint64_t stamp_ns) const { return stamp_ns >= begin_ns && stamp_ns < end_ns; }
  };

  /// kWarmupFrames pairs, then `frames` pairs at kRateHz; each image stamped with the system
  /// time just before its write.
  Window Publish(int frames) {
    const auto period =
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::seconds(1)) / kRateHz;
    auto next = std::chrono::steady_clock::now();
    Window window;
    for (int i = 0; i < kWarmupFrames + frames; ++i) {
      std::this_thread::sleep_until(next);
      if (i == kWarmupFrames) window.begin_ns = NowNs();
      Stamp(images_[0], NowNs());
      left_.Write(images_[0]);
      Stamp(images_[1], NowNs());
      right_.Write(images_[1]);
      next += period;
    }
    std::this_thread::sleep_until(next);
    window.end_ns = NowNs();
    window.frames = frames;
    return window;
  }

 private:
  nextview::dds::Participant participant_;
  nextview::dds::Writer<Image> left_, right_;
  Image images_[2];
};

/// A plain DDS reader of both topics beside the bridge: its own participant and WaitSet thread.
class PlainReader {
 public:
  struct Sample {
    std::size_t topic{0};
    std::uint64_t stamp_ns{0}, taken_ns{0};
  };

  PlainReader(int domain, const nextview::dds::Qos& qos)
      : participant_(DomainConfig(domain), "bench_plain_reader"),
        left_(participant_, kTopics[0], qos),
        right_(participant_, kTopics[1], qos) {
    samples_.reserve(4096);
    loop_.OnData(left_, [this] { Take(left_, 0); });
    loop_.OnData(right_, [this] { Take(right_, 1); });
    thread_ = std::thread([this] { loop_.Run(); });
  }
  ~PlainReader() {
    loop_.Stop();
    thread_.join();
  }
  PlainReader(const PlainReader&) = delete;
  PlainReader& operator=(const PlainReader&) = delete;

  std::vector<Sample> Samples() const {
    const std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  void Take(nextview::dds::Reader<Image>& reader, std::size_t topic) {
    reader.TakeAll([&](const Image& image, const auto&) {
      const std::uint64_t taken_ns = NowNs();
      const std::lock_guard lock(mutex_);
      samples_.push_back({topic, StampNs(image), taken_ns});
    });
  }

  nextview::dds::Participant participant_;
  nextview::dds::Reader<Image> left_, right_;
  nextview::dds::WaitSetLoop loop_;
  mutable std::mutex mutex_;
  std::vector<Sample> samples_;
  std::thread thread_;
};

/// The FoxgloveBridge component on a participant and thread of its own, port 0; stopped and
/// joined on destruction.
class BridgeUnderTest {
 public:
  explicit BridgeUnderTest(int domain)
      : config_root_(YAML::Load("foxglove_bridge: {port: 0}")),
        participant_(DomainConfig(domain), "nextview_foxglove_bridge"),
        context_{participant_, config_root_},
        bridge_("foxglove_bridge", context_),
        thread_([this] { bridge_.Run(); }) {}
  ~BridgeUnderTest() {
    bridge_.Stop();
    thread_.join();
  }
  BridgeUnderTest(const BridgeUnderTest&) = delete;
  BridgeUnderTest& operator=(const BridgeUnderTest&) = delete;

  [[nodiscard]] std::uint16_t port() const { return bridge_.port(); }
  /// The bridge's status counters and gauges whose name starts with `prefix`, summed.
  std::uint64_t StatusSum(const std::string& prefix) {
    const auto snapshot = bridge_.status().Snapshot(nextview_msgs::msg::ComponentStatus_Constants::STATE_RUNNING);
    std::uint64_t sum = 0;
    for (const auto& counter : snapshot.counters())
      if (counter.name().rfind(prefix, 0) == 0) sum += counter.value();
    return sum;
  }

 private:
  YAML::Node config_root_;
  nextview::dds::Participant participant_;
  nextview::component::Context context_;
  nextview::foxglove::FoxgloveBridge bridge_;
  std::thread thread_;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}
double Median(const std::vector<double>& v) { return Percentile(v, 0.5); }
double Ms(std::uint64_t later_ns, std::uint64_t earlier_ns) {
  return static_cast<double>(static_cast<std::int64_t>(later_ns - earlier_ns)) / 1e6;
}

struct Row {
  int clients{0};
  double published_hz{0};
  std::vector<double> client_hz;  ///< per client, the slower of its two topics
  double delivered{0};            ///< the least any client got of what was published, per topic
  std::vector<double> bridge_ms, e2e_ms, dds_ms;
  double dds_hz{0};
  std::uint64_t dropped{0}, forwarded{0}, malformed{0};
  int fresh_bridges{0};  ///< bridges given up on (clients not subscribed or readers not matched in time)
};

/// A fresh bridge watched by `k` subscribed clients.
struct Watched {
  std::unique_ptr<BridgeUnderTest> bridge;
  std::vector<std::unique_ptr<FoxgloveClient>> clients;  ///< closed before the bridge goes
};

/// A bridge that has run for kSettle with `k` clients subscribed to both images, once its tap's
/// readers have joined the plain one on both writers; nullopt (saying why on stderr) when the
/// clients were not subscribed or the readers not matched within kMatchTimeout.
std::optional<Watched> Watch(int k, const Args& args, Publisher& publisher) {
  Watched watched;
  watched.bridge = std::make_unique<BridgeUnderTest>(args.domain);
  std::this_thread::sleep_for(kSettle);
  std::vector<std::string> ros_topics;
  for (const auto& t : kTopics) ros_topics.push_back("/" + t);
  for (int i = 0; i < k; ++i)
    watched.clients.push_back(std::make_unique<FoxgloveClient>(watched.bridge->port(), ros_topics));
  for (auto& client : watched.clients) {
    if (!client->WaitSubscribed(kMatchTimeout)) {
      const std::string error = client->error();
      std::cerr << fmt::format("a client was not subscribed in {} s ({}); a fresh bridge\n",
                               kMatchTimeout.count() / 1000,
                               error.empty() ? "the bridge had not offered both topics" : error);
      return std::nullopt;
    }
  }
  // The bridge reads a topic once subscribed: its tap's reader joins the plain one.
  if (publisher.WaitForMatched(2, kMatchTimeout)) return watched;
  std::cerr << fmt::format("the writers did not match the bridge's readers in {} s ({}); a fresh bridge\n",
                           kMatchTimeout.count() / 1000, publisher.Matched());
  return std::nullopt;
}

Row MeasureClients(int k, const Args& args, Publisher& publisher, PlainReader& plain) {
  Row row;
  row.clients = k;
  std::optional<Watched> watched;
  for (int attempt = 1;; ++attempt) {
    watched = Watch(k, args, publisher);
    if (watched) break;
    if (attempt == kSetupAttempts) throw std::runtime_error(fmt::format("no bridge was watched in {} tries", attempt));
    ++row.fresh_bridges;
  }
  BridgeUnderTest& bridge = *watched->bridge;
  auto& clients = watched->clients;

  const std::uint64_t forwarded_before = bridge.StatusSum("forwarded");
  const Publisher::Window window = publisher.Publish(args.seconds * kRateHz);
  std::this_thread::sleep_for(kDrain);
  row.dropped = bridge.StatusSum("dropped./");
  row.forwarded = bridge.StatusSum("forwarded") - forwarded_before;
  row.published_hz = window.frames / window.seconds();

  row.delivered = 1.0;
  for (const auto& client : clients) {
    std::vector<int> per_topic(kTopics.size(), 0);
    for (const FoxgloveFrame& f : client->Frames()) {
      if (!window.Contains(f.stamp_ns)) continue;
      ++per_topic[f.topic];
      row.bridge_ms.push_back(Ms(f.received_ns, f.log_time_ns));
      row.e2e_ms.push_back(Ms(f.received_ns, f.stamp_ns));
    }
    const int least = *std::min_element(per_topic.begin(), per_topic.end());
    row.client_hz.push_back(least / window.seconds());
    row.delivered = std::min(row.delivered, static_cast<double>(least) / window.frames);
    row.malformed += client->malformed();
  }
  std::vector<int> plain_per_topic(kTopics.size(), 0);
  for (const auto& s : plain.Samples()) {
    if (!window.Contains(s.stamp_ns)) continue;
    ++plain_per_topic[s.topic];
    row.dds_ms.push_back(Ms(s.taken_ns, s.stamp_ns));
  }
  row.dds_hz = *std::min_element(plain_per_topic.begin(), plain_per_topic.end()) / window.seconds();
  clients.clear();  // closed before the bridge goes
  return row;
}

void PrintTable(const std::vector<Row>& rows, const Args& args) {
  std::cout << fmt::format(
      "640x480 rgb8 stereo pair ({} KiB per image) at {} Hz, {} s per row after {} unkept pairs; {}; "
      "one process (Fast DDS delivers intra-process), domain {}\n",
      kWidth * kHeight * 3 / 1024, kRateHz, args.seconds, kWarmupFrames,
      args.best_effort ? "best effort, keep last 5 (SensorData)" : "reliable, keep last 2 (the camera's QoS)",
      args.domain);
  std::cout << "bridge: client receive - log time (the bridge's DDS reception); e2e: client receive - header stamp; "
               "DDS: a plain reader's take - header stamp; system clock, ms median / p99; dropped: the bridge's "
               "dropped.<topic> gauges, warm-up included\n";
  std::cout << fmt::format("{:>7} | {:>6} | {:>10} | {:>9} | {:>15} | {:>15} | {:>15} | {:>6} | {:>9} | {:>7}\n",
                           "clients", "pub Hz", "Hz/client", "delivered", "bridge ms", "e2e ms", "DDS e2e ms", "DDS Hz",
                           "e2e ratio", "dropped");
  for (const Row& r : rows) {
    const double least_hz = *std::min_element(r.client_hz.begin(), r.client_hz.end());
    const double e2e = Median(r.e2e_ms), dds = Median(r.dds_ms);
    std::cout << fmt::format(
        "{:>7} | {:>6.1f} | {:>10.1f} | {:>8.1f}% | {:>6.2f} / {:>6.2f} | {:>6.2f} / {:>6.2f} | {:>6.2f} / {:>6.2f} | "
        "{:>6.1f} | {:>8.2f}x | {:>7}\n",
        r.clients, r.published_hz, least_hz, 100 * r.delivered, Median(r.bridge_ms), Percentile(r.bridge_ms, 0.99), e2e,
        Percentile(r.e2e_ms, 0.99), dds, Percentile(r.dds_ms, 0.99), r.dds_hz, dds > 0 ? e2e / dds : 0, r.dropped);
  }
  for (const Row& r : rows) {
    std::string per_client;
    for (const double hz : r.client_hz) per_client += fmt::format(" {:.1f}", hz);
    std::cout << fmt::format(
        "{} client(s): Hz per client{}; samples forwarded {}; malformed frames {}{}\n", r.clients, per_client,
        r.forwarded, r.malformed,
        r.fresh_bridges ? fmt::format("; {} bridge(s) replaced (not watched in time)", r.fresh_bridges) : "");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = ParseArgs(argc, argv);
  if (!args) {
    std::cerr << "usage: bench_foxglove_bridge [--seconds N] [--clients K,K,...] [--domain ID] [--best-effort] [--log "
                 "LEVEL]\n";
    return 2;
  }
  try {
    nextview::log::SetLevel(args->log_level);
    const nextview::dds::Qos qos =
        args->best_effort ? nextview::dds::Qos::SensorData() : nextview::dds::Qos::Default().KeepLast(2);
    Publisher publisher(args->domain, qos);
    PlainReader plain(args->domain, qos);
    if (!publisher.WaitForMatched(1, kSetupTimeout))
      throw std::runtime_error("the plain reader did not match the writers");
    std::vector<Row> rows;
    for (const int k : args->clients) {
      std::cerr << fmt::format("{} client(s): {} s...\n", k, args->seconds + kWarmupFrames / kRateHz);
      rows.push_back(MeasureClients(k, *args, publisher, plain));
    }
    PrintTable(rows, *args);
  } catch (const std::exception& e) {
    std::cerr << "bench_foxglove_bridge: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
