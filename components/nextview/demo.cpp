#include "components/nextview/demo.hpp"

#include "common/component/runner.hpp"
#include "common/dds/discovery.hpp"
#include "common/dds/endpoint.hpp"
#include "components/diagnostics/link_check.hpp"
#include "components/recorder/recorder.hpp"
#include "common/sim/image.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace nextview::app {
namespace {

/// Starts this executable again as `nextview run echo camera` with the same domain.
pid_t SpawnChild(int domain_id) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string domain = "dds.domain_id=" + std::to_string(domain_id);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    execl(self.c_str(), self.c_str(), "run", "echo", "camera", "--set", domain.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

}  // namespace

int RunDemo(const DemoOptions& options) {
  std::ostringstream report;
  const auto say = [&](const std::string& line) {
    std::cout << line << std::endl;
    report << line << "\n";
  };
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");
  say("nextview demo: the perception loop (recognizer, scene model, planner) is not built yet;");
  say("this run shows the parts that exist: components in two processes over DDS, the simulated");
  say("stereo camera moving between viewpoints, ROS 2 topic names and types, status heartbeats,");
  say("discovery, recording and a clean shutdown.");
  say(fmt::format("1. started `nextview run echo camera` as a second process on DDS domain {}", dds_config.domain_id));
  const pid_t child = SpawnChild(dds_config.domain_id);

  std::filesystem::create_directories(options.out_dir);
  const std::string recording = (std::filesystem::path(options.out_dir) / "demo.mcap").string();
  recorder::RecordOptions record_options;
  record_options.output_path = recording;
  recorder::Recorder recorder(dds_config, record_options);
  std::thread recording_thread([&] { recorder.Run(); });
  // The echo's pong and status writers are recorded before the first ping goes out.
  for (int i = 0; i < 100 && recorder.subscribed() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));

  dds::TopicDiscovery discovery(dds_config);
  dds::Participant participant(dds_config, "nextview_demo");
  // Deep enough for the heartbeats of every component in the child.
  dds::Reader<nextview_msgs::msg::ComponentStatus> status(participant, "nextview/status", dds::Qos::Status().KeepLast(50));
  dds::Reader<sensor_msgs::msg::Image> left_images(participant, "camera/left/image_raw", dds::Qos::Default().KeepLast(2));
  dds::Reader<geometry_msgs::msg::PoseStamped> camera_pose(participant, "camera/pose", dds::Qos::Latched());
  dds::Reader<nextview_msgs::msg::GroundTruth> ground_truth(participant, "sim/ground_truth", dds::Qos::Latched());
  dds::Writer<nextview_msgs::msg::ViewpointCommand> go_to(participant, "camera/goto");
  YAML::Node root = options.config_root;
  config::ApplyOverride(root, "ping.count=" + std::to_string(options.pings));
  config::ApplyOverride(root, "ping.readers=2");  // the echo and the recorder
  component::Context context{participant, root};
  diagnostics::Ping ping("ping", context);
  int rc = 0;
  // The simulated camera: its latched start pose and ground truth, then the paper's moves.
  if (auto truth = ground_truth.WaitTakeOne(std::chrono::seconds(120))) {
    say(fmt::format("2. the simulated camera shows scene '{}' with {} objects (ground truth on /sim/ground_truth)",
                    truth->scene_name(), truth->objects().size()));
    std::uint64_t sequence = 0;
    for (const std::uint32_t viewpoint : {5u, 2u}) {  // the paper's sequence from viewpoint 6 (Fig. 4b)
      while (left_images.TakeOne()) {
      }
      go_to.WaitForMatched(1, std::chrono::seconds(10));
      nextview_msgs::msg::ViewpointCommand command;
      component::StampNow(command.header().stamp());
      command.header().frame_id("world");
      command.sequence_number(++sequence);
      command.viewpoint_id(viewpoint);
      go_to.Write(command);
      sensor_msgs::msg::Image image;
      if (left_images.WaitTakeOne(image, std::chrono::seconds(30))) {
        sim::ImageU8 png(static_cast<int>(image.width()), static_cast<int>(image.height()), 3);
        png.data = image.data();
        const auto path = std::filesystem::path(options.out_dir) / fmt::format("viewpoint{}_left.png", viewpoint);
        sim::WritePng(path, png);
        std::string where;
        if (auto pose = camera_pose.WaitTakeOne(std::chrono::seconds(5)))
          where = fmt::format(" from ({:.2f}, {:.2f}, {:.2f}) m", pose->pose().position().x(),
                              pose->pose().position().y(), pose->pose().position().z());
        say(fmt::format("   moved to viewpoint {}: {}x{} stereo pair{}, left image saved as {}", viewpoint, image.width(),
                        image.height(), where, path.string()));
      } else {
        say(fmt::format("   no image after moving to viewpoint {}", viewpoint));
        rc = 1;
      }
    }
  } else {
    say("2. the camera sent no ground truth within 120 s");
    rc = 1;
  }

  try {
    ping.Run();
    const auto s = ping.summary();
    say(fmt::format("3. sent {} sensor_msgs/Image pings of 1.8 MiB (a 640x480 RGB stereo pair) on /nextview/ping;",
                    s.sent));
    say(fmt::format("   {} came back on /nextview/pong: one-way latency median {:.3f} ms, p90 {:.3f} ms, max {:.3f} ms",
                    s.received, s.median_ms, s.p90_ms, s.max_ms));
    if (s.received != s.sent) rc = 1;
  } catch (const std::exception& e) {
    say(std::string("2. the link check failed: ") + e.what());
    rc = 1;
  }

  // The echo's heartbeat: its counters as it reports them on /nextview/status.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  std::string echo_counters = "none received";
  status.TakeAll([&](const nextview_msgs::msg::ComponentStatus& st, const auto&) {
    if (st.component_name() != "echo") return;
    echo_counters.clear();
    for (const auto& c : st.counters()) echo_counters += fmt::format("{}={} ", c.name(), c.value());
    echo_counters += fmt::format("(pid {}, up {:.1f} s)", st.pid(), st.uptime_s());
  });
  say("4. echo's heartbeat on /nextview/status: " + echo_counters);

  say("5. topics discovered on the domain (ROS 2 name, type, writers/readers):");
  for (const auto& topic : discovery.Topics()) {
    say(fmt::format("     {:<24} {:<42} {}/{}", dds::ToRosTopicName(topic.dds_name), dds::ToRosTypeName(topic.type_name),
                    topic.writers, topic.readers));
  }

  const auto stop_start = std::chrono::steady_clock::now();
  kill(child, SIGINT);
  int child_status = 0;
  waitpid(child, &child_status, 0);
  const double stop_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stop_start).count();
  const int child_rc = WIFEXITED(child_status) ? WEXITSTATUS(child_status) : 128 + WTERMSIG(child_status);
  say(fmt::format("6. sent SIGINT to the child: it exited with status {} after {:.0f} ms", child_rc, stop_ms));
  if (child_rc != 0) rc = 1;

  recorder.Stop();
  recording_thread.join();
  std::string recorded;
  for (const auto& [topic, count] : recorder.stats().messages_per_topic)
    recorded += fmt::format("{}{} {}", recorded.empty() ? "" : ", ", topic, count);
  say(fmt::format("7. recorded the run into {} (MCAP, ROS 2 profile), messages per topic: {}", recording, recorded));
  say("   open it in Foxglove (Open local file) or play it with `nextview replay` / `ros2 bag play`");

  const auto report_path = std::filesystem::path(options.out_dir) / "demo.txt";
  std::ofstream(report_path) << report.str();
  std::cout << (rc == 0 ? "demo finished; " : "demo FAILED; ") << "report written to " << report_path.string()
            << std::endl;
  return rc;
}

}  // namespace nextview::app
