// The whole loop with a robot on another DDS implementation: `nextview demo` with the camera's
// motion external, the Cyclone DDS robot (tests/interop/cyclone/robot_peer.c) carrying it to
// each goal the planner sends. The robot answers with its pose on /tf alone, so the camera must
// see each arrival in the pose. DDS domain 229.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

#include "common/dds/discovery.hpp"
#include "common/world/world.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"
#include "robot_peer.hpp"

namespace nextview::test {
namespace {

using std::chrono::milliseconds;
using std::chrono::minutes;
using std::chrono::seconds;

constexpr int kDomain = 229;

/// A fresh folder under the temp directory, removed with everything in it at the end.
struct TempDir {
  explicit TempDir(const std::string& name) : path(std::filesystem::temp_directory_path() / name) {
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::filesystem::path path;
};

int CountMatches(const std::string& text, const std::regex& pattern) {
  return static_cast<int>(
      std::distance(std::sregex_iterator(text.begin(), text.end(), pattern), std::sregex_iterator()));
}

TEST(CycloneRobotLoop, DemoWithTheCameraOnTheCycloneRobotFindsEveryObject) {
  // The camera starts where the loop starts: the default start viewpoint (the paper's VP6).
  const world::WorldConfig world;
  const Eigen::Isometry3d X_world_start = world::LoadViewpoints(world).Find(world.start_viewpoint)->X_world_camera;
  Process robot(RobotPeerArgv(kDomain, X_world_start, 600.0));

  // Who publishes what on the domain.
  dds::TopicDiscovery discovery(DomainConfig(kDomain));

  const TempDir out("nextview_cyclone_robot_loop_" + std::to_string(getpid()));
  Process demo({NEXTVIEW_BINARY, "demo", "--scene", "kitchen-fig4", "--out", out.path.string(), "--set",
                "camera.motion=external", "--set", "dds.domain_id=" + std::to_string(kDomain)});
  // The most writers each topic had at once while the loop ran (discovery forgets those gone).
  std::map<std::string, int> most_writers;
  std::optional<int> exit_code;
  const auto deadline = std::chrono::steady_clock::now() + minutes(8);
  while (!(exit_code = demo.Wait(milliseconds(200))) && std::chrono::steady_clock::now() < deadline) {
    for (const auto& topic : discovery.Topics())
      most_writers[topic.dds_name] = std::max(most_writers[topic.dds_name], topic.writers);
  }
  const std::string demo_out = demo.Stdout() + demo.Stderr();
  const std::string robot_out = robot.Stdout() + robot.Stderr();
  ASSERT_TRUE(exit_code.has_value()) << "the demo ran past 8 min:\n" << demo_out << "\nrobot:\n" << robot_out;
  // 0: the loop terminated by its criterion with every object of the scene found.
  ASSERT_EQ(*exit_code, 0) << demo_out << "\nrobot:\n" << robot_out;

  // The robot made the moves: each step after the first is a goal it reached.
  const int steps = CountMatches(demo.Stdout(), std::regex(R"(\bstep \d+ at viewpoint)"));
  const int arrivals = CountMatches(robot.Stdout(), std::regex(R"(arrived at goal \d+ )"));
  EXPECT_GE(steps, 2) << demo_out;
  EXPECT_GE(arrivals, steps - 1) << "steps without a move of the robot:\n" << demo_out << "\nrobot:\n" << robot_out;

  // The camera saw each arrival in the robot's pose: nothing on the domain answered a move.
  EXPECT_GE(most_writers["rt/nextview/goal_pose"], 1) << "no planner goals";
  EXPECT_EQ(most_writers["rt/nextview/move_result"], 0) << "something answered moves: the camera moved itself?";

  robot.Signal(SIGTERM);
  EXPECT_EQ(robot.Wait(seconds(10)), 0) << robot.Stdout() << robot.Stderr();
}

}  // namespace
}  // namespace nextview::test
