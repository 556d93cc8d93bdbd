// The live view as Foxglove sees it: Foxglove's own WebSocket client (@foxglove/ws-protocol)
// and ROS 2 reader (@foxglove/rosmsg2-serialization), in tests/interop/js/foxglove_check.mjs,
// against `nextview run foxglove_bridge` and `nextview demo --processes`. DDS domains 60-69,
// WebSocket ports 18760-18769.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "common/component/robot_contract.hpp"
#include "common/dds/endpoint.hpp"
#include "dds_test_util.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "tests/support/process.hpp"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::test {
namespace {

using namespace std::chrono_literals;

struct TempDir {
  TempDir() : path(std::filesystem::temp_directory_path() / ("nextview_foxglove_" + std::to_string(getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::filesystem::path path;
};

std::string Url(int port) { return "ws://127.0.0.1:" + std::to_string(port); }

/// `node foxglove_check.mjs MODE URL ARGS...`
std::vector<std::string> Check(const std::string& mode, int port, std::vector<std::string> args) {
  std::vector<std::string> argv{NODE_BINARY, FOXGLOVE_CHECK, mode, Url(port)};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

/// `nextview run COMPONENTS... --set dds.domain_id=DOMAIN --set foxglove_bridge.port=PORT ...`
std::vector<std::string> RunComponents(std::vector<std::string> components, int domain, int port,
                                       std::vector<std::string> sets = {}) {
  std::vector<std::string> argv{NEXTVIEW_BINARY, "run"};
  argv.insert(argv.end(), components.begin(), components.end());
  sets.push_back("dds.domain_id=" + std::to_string(domain));
  sets.push_back("foxglove_bridge.port=" + std::to_string(port));
  for (const auto& s : sets) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

std::string Report(const Process& p) {
  return "stdout:\n" + p.Stdout() + "\nstderr (tail):\n" +
         p.Stderr().substr(p.Stderr().size() > 3000 ? p.Stderr().size() - 3000 : 0);
}

/// Resident memory of a process, kB (0 when it is gone).
long ResidentKb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

TEST(FoxgloveBridge, FoxgloveClientsWatchTheWholeDemoLiveAndDecodeEveryMessage) {
  constexpr int kDomain = 60, kPort = 18760;
  TempDir out;
  Process demo({NEXTVIEW_BINARY, "demo", "--processes", "--no-record", "--out", out.path.string(), "--set",
                "dds.domain_id=" + std::to_string(kDomain), "--set", "foxglove_bridge.port=" + std::to_string(kPort)});
  const std::string topics =
      "/camera/left/image_raw,/camera/right/image_raw,/camera/left/camera_info,/scene_model/objects,"
      "/scene_model/markers,/scene_model/octomap_markers,/planner/plan,/planner/viewpoint_markers,/tf,"
      "/tf_static,/nextview/status";
  // Foxglove's current subprotocol name, and the newer one, on two clients at once.
  Process client(Check("watch", kPort,
                       {"--subscribe", topics, "--expect-topics", topics + ",/recognizer/measurement,/camera/pose",
                        "--layout", FOXGLOVE_LAYOUT, "--duration-s", "400"}));
  Process sdk_client(Check(
      "watch", kPort,
      {"--subprotocol", "foxglove.sdk.v1", "--subscribe", "/planner/plan,/nextview/status", "--duration-s", "400"}));
  ASSERT_EQ(demo.Wait(500s), 0) << Report(demo);
  // The demo's end closes the bridge, which ends both clients.
  EXPECT_EQ(client.Wait(30s), 0) << Report(client);
  EXPECT_EQ(sdk_client.Wait(30s), 0) << Report(sdk_client);
  EXPECT_NE(sdk_client.Stdout().find("\"subprotocol\": \"foxglove.sdk.v1\""), std::string::npos) << Report(sdk_client);
  std::cout << "what the client saw:\n" << client.Stdout();
}

TEST(FoxgloveBridge, AStalledClientLosesItsOwnImagesWhileAnotherGetsEveryHeartbeat) {
  constexpr int kDomain = 61, kPort = 18761;
  // 2 MiB per client: a few stereo pairs; the camera renders as fast as it can.
  Process bridge(RunComponents({"camera", "foxglove_bridge"}, kDomain, kPort,
                               {"camera.rate_hz=30", "foxglove_bridge.send_buffer_limit_bytes=2097152"}));
  Process client(
      Check("stall", kPort,
            {"--subscribe", "/camera/left/image_raw,/camera/right/image_raw,/nextview/status", "--stall-s", "10"}));
  std::this_thread::sleep_for(5s);
  const long rss_start_kb = ResidentKb(bridge.pid());
  long rss_peak_kb = rss_start_kb;
  while (!client.Wait(200ms)) rss_peak_kb = std::max(rss_peak_kb, ResidentKb(bridge.pid()));
  EXPECT_EQ(client.Wait(1s), 0) << Report(client);
  std::cout << "what the clients saw:\n"
            << client.Stdout() << "bridge resident memory " << rss_start_kb << " kB -> peak " << rss_peak_kb << " kB\n";
  // Bounded: the stalled client's queue holds at most twice its limit.
  EXPECT_LT(rss_peak_kb - rss_start_kb, 64 * 1024) << rss_start_kb << " kB -> " << rss_peak_kb << " kB";
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, APortInUseEndsTheBridgeUnlessItIsOptionalAndBadOptionsAreNamed) {
  constexpr int kDomain = 68, kPort = 18768;
  Process first(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (first.Stderr().find("Foxglove WebSocket server on") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(50ms);
  Process second(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  EXPECT_EQ(second.Wait(20s), 1) << Report(second);
  EXPECT_NE(second.Stderr().find("cannot listen on 127.0.0.1:" + std::to_string(kPort)), std::string::npos)
      << Report(second);
  // As the demo runs it: without the port, the rest goes on.
  Process optional(RunComponents({"foxglove_bridge"}, kDomain, kPort, {"foxglove_bridge.required=false"}));
  EXPECT_FALSE(optional.Wait(3s)) << Report(optional);
  EXPECT_NE(optional.Stderr().find("running on without a live view"), std::string::npos) << Report(optional);
  optional.Signal(SIGINT);
  EXPECT_EQ(optional.Wait(10s), 0) << Report(optional);
  first.Signal(SIGINT);
  EXPECT_EQ(first.Wait(10s), 0) << Report(first);

  Process bad_port(RunComponents({"foxglove_bridge"}, kDomain, 70000));
  EXPECT_EQ(bad_port.Wait(20s), 2) << Report(bad_port);
  EXPECT_NE(bad_port.Stderr().find("foxglove_bridge.port"), std::string::npos) << Report(bad_port);
  Process bad_address(RunComponents({"foxglove_bridge"}, kDomain, kPort, {"foxglove_bridge.address=not-an-address"}));
  EXPECT_EQ(bad_address.Wait(20s), 1) << Report(bad_address);
  EXPECT_NE(bad_address.Stderr().find("not-an-address"), std::string::npos) << Report(bad_address);
}

TEST(FoxgloveBridge, UnsubscribingStopsTheData) {
  constexpr int kDomain = 67, kPort = 18767;
  Process bridge(RunComponents({"camera", "foxglove_bridge"}, kDomain, kPort, {"camera.rate_hz=10"}));
  // 15 s of images and heartbeats (the camera's start included), then unsubscribed: nothing may come after.
  Process client(
      Check("watch", kPort,
            {"--subscribe", "/camera/left/image_raw,/camera/right/image_raw,/nextview/status", "--duration-s", "6"}));
  EXPECT_EQ(client.Wait(90s), 0) << Report(client);
  EXPECT_NE(client.Stdout().find("\"after_unsubscribe\": 0"), std::string::npos) << Report(client);
  EXPECT_NE(client.Stdout().find("\"server_closed\": false"), std::string::npos) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, MalformedClientFramesGetAnErrorStatusAndHarmNoOne) {
  constexpr int kDomain = 62, kPort = 18762;
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  Process client(Check("malformed", kPort, {}));
  EXPECT_EQ(client.Wait(60s), 0) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, ClientsPublishGoalPosesInTheWorldFrameOnlyWhenAllowed) {
  constexpr int kDomain = 63, kPort = 18763;
  dds::Participant participant(DomainConfig(kDomain), "goal_listener");
  dds::Reader<geometry_msgs::msg::PoseStamped> goals(participant, component::kGoalPoseTopic, dds::Qos::Default());
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort, {"foxglove_bridge.client_publish=true"}));
  // One goal in the world frame (taken), one in "map" and one cut short (both refused).
  Process client(Check("publish", kPort, {"--topic", "/nextview/goal_pose"}));
  EXPECT_EQ(client.Wait(60s), 0) << Report(client);
  std::vector<geometry_msgs::msg::PoseStamped> received;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (received.empty() && std::chrono::steady_clock::now() < deadline) {
    goals.TakeAll([&](const geometry_msgs::msg::PoseStamped& p, const auto&) { received.push_back(p); });
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].header().frame_id(), "world");
  EXPECT_DOUBLE_EQ(received[0].pose().position().x(), 0.25);
  EXPECT_DOUBLE_EQ(received[0].pose().orientation().w(), 1.0);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, WithoutClientPublishAClientGoalIsRefused) {
  constexpr int kDomain = 64, kPort = 18764;
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  Process client(Check("publish", kPort, {"--topic", "/nextview/goal_pose", "--expect-refusal", "1"}));
  EXPECT_EQ(client.Wait(60s), 0) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, AChannelComesWithItsWriterAndGoesWithIt) {
  constexpr int kDomain = 66, kPort = 18766;
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  Process client(Check("follow", kPort, {"--topic", "/camera/pose", "--duration-s", "60"}));
  {
    dds::Participant participant(DomainConfig(kDomain), "pose_source");
    dds::Writer<geometry_msgs::msg::PoseStamped> pose(participant, "camera/pose", dds::Qos::Default());
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (client.Stdout().find("advertised") == std::string::npos && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(50ms);
    ASSERT_NE(client.Stdout().find("advertised"), std::string::npos) << Report(client);
  }  // the writer leaves
  EXPECT_EQ(client.Wait(60s), 0) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, ALatchedSampleReachesEveryClientThatSubscribes) {
  constexpr int kDomain = 69, kPort = 18769;
  dds::Participant participant(DomainConfig(kDomain), "static_frames");
  dds::Writer<tf2_msgs::msg::TFMessage> tf_static(participant, "tf_static", dds::Qos::Latched());
  tf2_msgs::msg::TFMessage frames;
  frames.transforms().resize(1);
  frames.transforms()[0].header().frame_id("camera_left_optical");
  frames.transforms()[0].child_frame_id("camera_right_optical");
  frames.transforms()[0].transform().translation().x(0.12);
  frames.transforms()[0].transform().rotation().w(1.0);
  tf_static.Write(frames);  // once, before anyone watches
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort));
  Process client(Check("latched", kPort, {"--topic", "/tf_static"}));
  EXPECT_EQ(client.Wait(60s), 0) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

TEST(FoxgloveBridge, WithSimTimeFoxglovesTimeFollowsTheClockTopic) {
  constexpr int kDomain = 65, kPort = 18765;
  dds::Participant participant(DomainConfig(kDomain), "clock_source");
  dds::Writer<rosgraph_msgs::msg::Clock> clock(participant, "clock", dds::Qos::SensorData());
  Process bridge(RunComponents({"foxglove_bridge"}, kDomain, kPort, {"foxglove_bridge.use_sim_time=true"}));
  Process client(Check("time", kPort, {"--time-range-s", "5000,5100", "--duration-s", "5"}));
  // A replay's clock: 5000 s on, 50 ms a tick, until the client is done.
  for (int i = 0; !client.Wait(std::chrono::milliseconds(50)); ++i) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(5000 + i / 20);
    c.clock().nanosec(static_cast<std::uint32_t>((i % 20) * 50'000'000));
    clock.Write(c);
  }
  EXPECT_EQ(client.Wait(1s), 0) << Report(client);
  bridge.Signal(SIGINT);
  EXPECT_EQ(bridge.Wait(10s), 0) << Report(bridge);
}

}  // namespace
}  // namespace nextview::test
