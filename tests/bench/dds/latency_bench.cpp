// Latency and throughput between two processes on one host: sensor_msgs/Image samples of
// 1 KiB, 1 MiB and 1.8 MiB (a 640x480 RGB stereo pair) sent to an echo process and back,
// through nextview's wrappers and through a plain Fast DDS program with the same XML profile,
// interleaved in rounds in the same run, next to a memcpy of the same size.
// Two one-way figures: measured directly (the ping carries its CLOCK_MONOTONIC send time, which
// every process on a host shares, and the echo reports its arrival time back), and round
// trip / 2 (which also counts the echo's own take-and-write).
// Usage: bench_dds_latency [--iterations N] [--profile XML]
#include "common/dds/endpoint.hpp"
#include "common/dds/waitset_loop.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using sensor_msgs::msg::Image;

namespace {

constexpr int kDomain = 231;
constexpr int kDefaultIterations = 300;
constexpr int kMinIterations = 10;
// Samples of a kind are sent in this many rounds, every kind in turn in each, so that a slow
// spell of the machine hits all alike; the first round starts each with a few unkept ones.
constexpr int kRounds = 10;
constexpr int kWarmup = 5;
constexpr int kMemcpyRepeats = 20;
constexpr std::chrono::seconds kMatchTimeout{20};
constexpr std::chrono::seconds kPongTimeout{2};
// How often an echo looks for its stop signal, and a plain reader for a sample.
constexpr std::chrono::milliseconds kEchoStopPoll{50};
constexpr std::chrono::milliseconds kPlainWaitPoll{100};
constexpr std::uint32_t kPlainWaitNs = 100'000'000;
// The target: a stereo pair one way in under this (median), through nextview.
constexpr double kTargetOneWayMs = 1.0;
const std::vector<std::size_t> kSizes = {1024, 1 << 20, 640 * 480 * 3 * 2};
const std::vector<std::string> kImpls = {"nextview", "plain"};

std::string PingTopic(const std::string& impl, std::size_t size) { return fmt::format("bench/{}/{}/ping", impl, size); }
std::string PongTopic(const std::string& impl, std::size_t size) { return fmt::format("bench/{}/{}/pong", impl, size); }

Image MakeImage(std::size_t bytes) {
  Image image;
  image.encoding("rgb8");
  image.height(1);
  image.width(static_cast<std::uint32_t>(bytes / 3));
  image.step(image.width() * 3);
  image.data().assign(bytes, 0x5a);
  return image;
}

// ---- plain Fast DDS: the same profile, the generated type, no nextview code ----
struct Plain {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;

  Plain(const std::string& profile_file, const std::string& out_topic, const std::string& in_topic) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    factory->load_XML_profiles_file(profile_file);
    participant = factory->create_participant_with_profile(kDomain, "nextview");
    if (!participant) throw std::runtime_error("plain: no participant");
    fdds::TypeSupport type(new sensor_msgs::msg::ImagePubSubType());
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    type.register_type(participant);
    publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    auto* out = participant->create_topic("rt/" + out_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* in = participant->create_topic("rt/" + in_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wqos = publisher->get_default_datawriter_qos();
    publisher->get_datawriter_qos_from_profile("nextview_writer", wqos);
    wqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wqos.history().depth = 2;
    fdds::DataReaderQos rqos = subscriber->get_default_datareader_qos();
    subscriber->get_datareader_qos_from_profile("nextview_reader", rqos);
    rqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rqos.history().depth = 2;
    writer = publisher->create_datawriter(out, wqos);
    reader = subscriber->create_datareader(in, rqos);
    if (!writer || !reader) throw std::runtime_error("plain: no writer/reader");
  }
  ~Plain() {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  bool Take(Image& image, std::chrono::milliseconds timeout) {
    fdds::SampleInfo info;
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      if (reader->take_next_sample(&image, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK &&
          info.valid_data)
        return true;
      reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, kPlainWaitNs));
    }
    return false;
  }
  std::size_t Matched() const {
    fdds::PublicationMatchedStatus w;
    writer->get_publication_matched_status(w);
    fdds::SubscriptionMatchedStatus r;
    reader->get_subscription_matched_status(r);
    return static_cast<std::size_t>(std::min(w.current_count, r.current_count));
  }
};

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// The ping's send time travels in header.stamp; the echo answers with the arrival delay in
// header.frame_id.
void StampSend(Image& image) {
  const auto ns = MonotonicNs();
  image.header().stamp().sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  image.header().stamp().nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
}
std::int64_t ArrivalNs(const Image& image) {
  const auto sent =
      static_cast<std::int64_t>(image.header().stamp().sec()) * 1'000'000'000 + image.header().stamp().nanosec();
  return MonotonicNs() - sent;
}
void MarkArrival(Image& image, std::int64_t arrival_ns) { image.header().frame_id(std::to_string(arrival_ns)); }
double ArrivalMs(const Image& image) { return static_cast<double>(std::stoll(image.header().frame_id())) / 1e6; }

volatile sig_atomic_t g_stop = 0;

int RunEcho(const std::string& impl, std::size_t size, const std::string& profile) {
  signal(SIGTERM, [](int) { g_stop = 1; });
  if (impl == "plain") {
    Plain plain(profile, PongTopic(impl, size), PingTopic(impl, size));
    Image image;
    while (!g_stop) {
      if (plain.Take(image, kPlainWaitPoll)) {
        MarkArrival(image, ArrivalNs(image));
        plain.writer->write(&image);
      }
    }
    return 0;
  }
  nextview::dds::DdsConfig config;
  config.domain_id = kDomain;
  config.profiles_file = profile;
  nextview::dds::Participant participant(config, "bench_echo");
  nextview::dds::Reader<Image> pings(participant, PingTopic(impl, size), nextview::dds::Qos::Default().KeepLast(2));
  nextview::dds::Writer<Image> pongs(participant, PongTopic(impl, size), nextview::dds::Qos::Default().KeepLast(2));
  nextview::dds::WaitSetLoop loop;
  // Take into our own sample (as the plain echo does) so the pong needs no extra copy.
  Image image;
  loop.OnData(pings, [&] {
    while (pings.TakeOne(image)) {
      MarkArrival(image, ArrivalNs(image));
      pongs.Write(image);
    }
  });
  loop.Every(kEchoStopPoll, [&] {
    if (g_stop) loop.Stop();
  });
  loop.Run();
  return 0;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double P90(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(0.9 * static_cast<double>(v.size() - 1))];
}

struct Args {
  int iterations{kDefaultIterations};
  std::string profile = NEXTVIEW_DEFAULT_PROFILE;
  /// Set in an echo child (started by this program with --echo IMPL SIZE).
  std::string echo_impl;
  std::size_t echo_size{0};
};

std::optional<Args> ParseArgs(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--iterations" && i + 1 < argc)
      args.iterations = std::max(kMinIterations, std::atoi(argv[++i]));
    else if (arg == "--profile" && i + 1 < argc)
      args.profile = argv[++i];
    else if (arg == "--echo" && i + 2 < argc) {
      args.echo_impl = argv[++i];
      args.echo_size = std::stoul(argv[++i]);
    } else {
      return std::nullopt;
    }
  }
  return args;
}

/// One echo process per implementation and size: this program again, with --echo.
std::vector<pid_t> StartEchoes(const std::string& profile) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::vector<pid_t> children;
  for (const auto& impl : kImpls) {
    for (const auto size : kSizes) {
      const pid_t pid = fork();
      if (pid == 0) {
        const std::string size_text = std::to_string(size);
        execl(self.c_str(), self.c_str(), "--profile", profile.c_str(), "--echo", impl.c_str(), size_text.c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
      }
      children.push_back(pid);
    }
  }
  return children;
}

void StopEchoes(const std::vector<pid_t>& children) {
  for (const pid_t pid : children) kill(pid, SIGTERM);
  for (const pid_t pid : children) waitpid(pid, nullptr, 0);
}

/// The ping sides, all in this process: nextview's writer and reader per size on one
/// participant, and a plain Fast DDS participant per size.
struct PingSides {
  explicit PingSides(const std::string& profile) : participant(Config(profile), "bench_ping") {
    for (const auto size : kSizes) {
      ours[size].writer = std::make_unique<nextview::dds::Writer<Image>>(participant, PingTopic("nextview", size),
                                                                         nextview::dds::Qos::Default().KeepLast(2));
      ours[size].reader = std::make_unique<nextview::dds::Reader<Image>>(participant, PongTopic("nextview", size),
                                                                         nextview::dds::Qos::Default().KeepLast(2));
      plain[size] = std::make_unique<Plain>(profile, PingTopic("plain", size), PongTopic("plain", size));
    }
  }
  static nextview::dds::DdsConfig Config(const std::string& profile) {
    nextview::dds::DdsConfig config;
    config.domain_id = kDomain;
    config.profiles_file = profile;
    return config;
  }
  /// Every ping side matched its echo within kMatchTimeout.
  bool Matched() {
    for (const auto size : kSizes) {
      if (!ours[size].writer->WaitForMatched(1, kMatchTimeout) ||
          !ours[size].reader->WaitForMatched(1, kMatchTimeout) ||
          !nextview::dds::detail::WaitFor([&] { return plain[size]->Matched(); }, 1, kMatchTimeout))
        return false;
    }
    return true;
  }
  /// One round trip of `ping`; false when the pong was lost.
  bool RoundTrip(const std::string& impl, std::size_t size, Image& ping, Image& received) {
    if (impl == "nextview") {
      ours[size].writer->Write(ping);
      return ours[size].reader->WaitTakeOne(received, kPongTimeout);
    }
    plain[size]->writer->write(&ping);
    return plain[size]->Take(received, kPongTimeout);
  }

  struct Ours {
    std::unique_ptr<nextview::dds::Writer<Image>> writer;
    std::unique_ptr<nextview::dds::Reader<Image>> reader;
  };
  nextview::dds::Participant participant;
  std::map<std::size_t, Ours> ours;
  std::map<std::size_t, std::unique_ptr<Plain>> plain;
};

struct Samples {
  std::map<std::pair<std::string, std::size_t>, std::vector<double>> one_way_ms, half_round_trip_ms;
  std::map<std::size_t, std::vector<double>> memcpy_ms;
};

/// `count` pings of one size through one implementation; the first `warmup` are not kept.
void Ping(PingSides& sides, const std::string& impl, std::size_t size, Image& ping, int count, int warmup,
          Samples& samples) {
  Image received;
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    StampSend(ping);
    const bool ok = sides.RoundTrip(impl, size, ping, received);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / 2;
    if (!ok) {
      std::cerr << impl << " " << size << ": lost a sample\n";
      continue;
    }
    if (i >= warmup) {
      samples.half_round_trip_ms[{impl, size}].push_back(ms);
      samples.one_way_ms[{impl, size}].push_back(ArrivalMs(received));
    }
  }
}

void TimeMemcpy(const Image& ping, std::size_t size, Samples& samples) {
  std::vector<std::uint8_t> destination(size);
  for (int i = 0; i < kMemcpyRepeats; ++i) {
    const auto t0 = Clock::now();
    std::memcpy(destination.data(), ping.data().data(), size);
    asm volatile("" : : "r"(destination.data()) : "memory");
    samples.memcpy_ms[size].push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
}

/// The implementations interleaved in rounds, each size in turn, next to a memcpy of it.
Samples Measure(PingSides& sides, int iterations) {
  Samples samples;
  for (int round = 0; round < kRounds; ++round) {
    for (const auto size : kSizes) {
      Image ping = MakeImage(size);
      const int warmup = round == 0 ? kWarmup : 0;
      for (const auto& impl : kImpls) Ping(sides, impl, size, ping, iterations / kRounds + warmup, warmup, samples);
      TimeMemcpy(ping, size, samples);
    }
  }
  return samples;
}

/// Prints the medians (p90); true when the target is met.
bool PrintTable(const Samples& samples, int iterations) {
  const auto mib_s = [](std::size_t bytes, double ms) {
    return ms > 0 ? static_cast<double>(bytes) / (1 << 20) / (ms / 1000) : 0;
  };
  const auto of = [](const auto& map, const auto& key) {
    const auto it = map.find(key);
    return it == map.end() ? std::vector<double>{} : it->second;
  };
  std::cout << fmt::format("{} samples per size and implementation, interleaved in {} rounds, medians (p90)\n",
                           iterations, kRounds);
  std::cout << "one-way: send to the echo's take, on the host's shared monotonic clock; rt/2: round trip / 2\n";
  std::cout << fmt::format("{:>8} | {:>17} {:>7} {:>7} | {:>17} {:>7} {:>7} | {:>10} | {:>7} {:>6}\n", "bytes",
                           "nextview one-way", "MiB/s", "rt/2", "plain one-way", "MiB/s", "rt/2", "ours/plain",
                           "memcpy", "GiB/s");
  bool target_met = true;
  for (const auto size : kSizes) {
    const auto o = of(samples.one_way_ms, std::pair{std::string("nextview"), size});
    const auto p = of(samples.one_way_ms, std::pair{std::string("plain"), size});
    const double om = Median(o), pm = Median(p), mm = Median(of(samples.memcpy_ms, size));
    std::cout << fmt::format(
        "{:>8} | {:>8.3f} ({:>6.3f}) {:>7.0f} {:>7.3f} | {:>8.3f} ({:>6.3f}) {:>7.0f} {:>7.3f} | {:>10.3f} | {:>7.4f} "
        "{:>6.1f}\n",
        size, om, P90(o), mib_s(size, om),
        Median(of(samples.half_round_trip_ms, std::pair{std::string("nextview"), size})), pm, P90(p), mib_s(size, pm),
        Median(of(samples.half_round_trip_ms, std::pair{std::string("plain"), size})), pm > 0 ? om / pm : 0, mm,
        mib_s(size, mm) / 1024);
    if (size == kSizes.back()) target_met = om < kTargetOneWayMs;
  }
  std::cout << fmt::format("target: a 1.8 MiB sample one-way in under 1 ms (median) through nextview: {}\n",
                           target_met ? "met" : "MISSED");
  return target_met;
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = ParseArgs(argc, argv);
  if (!args) {
    std::cerr << "usage: bench_dds_latency [--iterations N] [--profile XML]\n";
    return 2;
  }
  if (!args->echo_impl.empty()) return RunEcho(args->echo_impl, args->echo_size, args->profile);
  const std::vector<pid_t> children = StartEchoes(args->profile);
  PingSides sides(args->profile);
  if (!sides.Matched()) {
    std::cerr << "echo processes did not match\n";
    return 1;
  }
  const Samples samples = Measure(sides, args->iterations);
  StopEchoes(children);
  PrintTable(samples, args->iterations);
  return 0;
}
