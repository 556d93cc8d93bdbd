// The nextview executable as a user meets it: exit codes and messages for bad input, clean
// shutdown on signals, composition, discovery and heartbeats across processes.
#include "common/dds/endpoint.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>

namespace nextview::test {
namespace {

const std::string kNextview = NEXTVIEW_BINARY;

std::string Domain(int id) { return "dds.domain_id=" + std::to_string(id); }

TEST(Cli, InvalidConfigValueExitsWith2NamingFieldAndRange) {
  Process p({kNextview, "run", "echo", "--set", "dds.domain_id=500"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("dds.domain_id: 500 is outside the allowed range [0, 232]"), std::string::npos)
      << p.Stderr();
}

TEST(Cli, InvalidComponentOptionNamesItsField) {
  Process p({kNextview, "run", "ping", "--set", "ping.payload_bytes=-1", "--set", Domain(210)});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("ping.payload_bytes: -1 is outside the allowed range [0, 67108864]"), std::string::npos)
      << p.Stderr();
}

TEST(Cli, UnknownOptionKeyIsRejected) {
  Process p({kNextview, "run", "echo", "--set", "echo.ping_topc=x"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("echo.ping_topc: unknown option (known: ping_topic, pong_topic)"), std::string::npos)
      << p.Stderr();
}

TEST(Cli, UnknownLogLevelListsTheLevels) {
  Process p({kNextview, "run", "echo", "--set", "log.level=loud"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("log.level: \"loud\" is not one of [trace, debug, info, warn, error, critical, off]"),
            std::string::npos)
      << p.Stderr();
}

TEST(Cli, BrokenConfigFileIsRejectedWithItsPath) {
  const std::string path = ::testing::TempDir() + "/broken_nextview.yaml";
  std::ofstream(path) << "dds: {domain_id: [1, 2\n";
  Process p({kNextview, "run", "echo", "--config", path});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find(path), std::string::npos) << p.Stderr();
}

TEST(Cli, UnknownComponentListsTheKnownOnes) {
  Process p({kNextview, "run", "kamera"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("unknown component 'kamera'; known components: ping, echo"), std::string::npos)
      << p.Stderr();
}

TEST(Cli, ReplayOfAFileThatIsNotMcapNamesIt) {
  const std::string path = ::testing::TempDir() + "/not_a_recording.mcap";
  std::ofstream(path) << "just text";
  Process p({kNextview, "replay", path});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("'" + path + "' is not an MCAP file"), std::string::npos) << p.Stderr();
}

TEST(Cli, BadCommandLineOptionExitsWith2) {
  Process p({kNextview, "record", "--compression", "gzip"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("--compression"), std::string::npos) << p.Stderr();
}

TEST(Cli, CalibrateWithoutAJobIsRefusedBeforeItRenders) {
  Process p({kNextview, "calibrate", "--jobs", "0"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("--jobs"), std::string::npos) << p.Stderr();
}

TEST(Cli, DbBuildBuildsTheDatabaseOnceThenFindsItCached) {
  const std::string dir = ::testing::TempDir() + "/nextview_db_" + std::to_string(getpid());
  Process first({kNextview, "db", "build", "--dir", dir});
  ASSERT_EQ(first.Wait(std::chrono::seconds(120)), 0) << first.Stderr();
  EXPECT_NE(first.Stdout().find("built 100 classes"), std::string::npos) << first.Stdout();
  EXPECT_TRUE(std::filesystem::exists(dir + "/database.yaml"));
  Process second({kNextview, "db", "build", "--dir", dir});
  ASSERT_EQ(second.Wait(std::chrono::seconds(60)), 0) << second.Stderr();
  EXPECT_NE(second.Stdout().find("found 100 classes"), std::string::npos) << second.Stdout();
  // The same content hash both times.
  const auto hash = [](const std::string& out) { return out.substr(out.find("content hash")); };
  EXPECT_EQ(hash(first.Stdout()), hash(second.Stdout()));
  std::filesystem::remove_all(dir);
}

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"run", "topics", "demo", "eval", "record", "replay", "config"}) {  // db build: no --config
    Process p({kNextview, sub, "--help"});
    EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 0) << sub;
    EXPECT_NE(p.Stdout().find("--config"), std::string::npos) << sub << ": " << p.Stdout();
  }
  for (const char* sub : {"run", "launch", "demo", "eval", "config"}) {
    Process p({kNextview, sub, "--help"});
    EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 0) << sub;
    EXPECT_NE(p.Stdout().find("--profile"), std::string::npos) << sub << ": " << p.Stdout();
  }
}

// ---- configuration profiles (deploy/config/) ----

/// `nextview config ARGS...` parsed: every option of every component as a command gets it.
YAML::Node EffectiveConfig(std::vector<std::string> args) {
  args.insert(args.begin(), {kNextview, "config"});
  Process p(args);
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 0) << p.Stderr();
  return YAML::Load(p.Stdout());
}

// What the demo and the evaluation gave the planner before there were profiles.
const std::map<std::string, std::string> kExplorePlanner = {{"exploration_weight", "2000"},
                                                            {"explore_until_m3", "0.003"},
                                                            {"exploration_reveal_depth_m", "0.04"},
                                                            {"value_below_threshold", "false"},
                                                            {"exploration_tour", "true"},
                                                            {"tour_deep_share", "0.5"},
                                                            {"tour_hedge", "true"}};

// ---- viewpoints files ----

TEST(Cli, ViewpointsRingWritesTodaysRingAndCheckReadsIt) {
  const std::string path = ::testing::TempDir() + "/ring_" + std::to_string(getpid()) + ".yaml";
  Process ring({kNextview, "viewpoints", "ring", "-o", path});
  ASSERT_EQ(ring.Wait(std::chrono::seconds(10)), 0) << ring.Stderr();
  Process check({kNextview, "viewpoints", "check", path});
  ASSERT_EQ(check.Wait(std::chrono::seconds(10)), 0) << check.Stderr();
  EXPECT_NE(check.Stdout().find(path + ": 8 viewpoints (ids 1 2 3 4 5 6 7 8), 0 unreachable, no travel costs"),
            std::string::npos)
      << check.Stdout();
  Process more({kNextview, "viewpoints", "ring", "--count", "12", "--rings", "2", "-o", path});
  ASSERT_EQ(more.Wait(std::chrono::seconds(10)), 0) << more.Stderr();
  Process check_more({kNextview, "viewpoints", "check", path});
  ASSERT_EQ(check_more.Wait(std::chrono::seconds(10)), 0) << check_more.Stderr();
  EXPECT_NE(check_more.Stdout().find(": 24 viewpoints"), std::string::npos) << check_more.Stdout();
  std::filesystem::remove(path);
}

TEST(Cli, ViewpointsRingFlagIsRangeCheckedAsItsOption) {
  Process ring({kNextview, "viewpoints", "ring", "--count", "0", "-o", ::testing::TempDir() + "/never.yaml"});
  EXPECT_EQ(ring.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(ring.Stderr().find("world.ring_count: 0 is outside the allowed range [1, 360]"), std::string::npos)
      << ring.Stderr();
}

TEST(Cli, ViewpointsCheckOfABadFileExits2NamingFileLineAndField) {
  const std::string path = ::testing::TempDir() + "/bad_views_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << "viewpoints:\n  - id: 3\n    position: [1, 0, 0.5]\n    orientation: [0, 0, 0.5, 0.66]\n";
  Process check({kNextview, "viewpoints", "check", path});
  EXPECT_EQ(check.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(check.Stderr().find(path + ":4: viewpoints[0].orientation: quaternion norm 0.828 is not 1 (within 0.001)"),
            std::string::npos)
      << check.Stderr();
  std::filesystem::remove(path);
}

TEST(Cli, ConfigShowsTheWorldSectionAndNoComponentHasViewpointOptions) {
  const YAML::Node root = EffectiveConfig({"--set", "world.ring_count=12"});
  ASSERT_TRUE(root["world"]) << YAML::Dump(root);
  EXPECT_EQ(root["world"]["ring_count"].as<int>(), 12);
  EXPECT_EQ(root["world"]["start_viewpoint"].as<int>(), 6);
  EXPECT_EQ(root["world"]["frame"].as<std::string>(), "world");
  for (const char* component : {"camera", "recognizer", "planner"})
    for (const auto& option : root[component])
      EXPECT_NE(option.first.as<std::string>().rfind("viewpoint_", 0), 0u) << component;
  EXPECT_FALSE(root["scene_model"]["workspace_min_x_m"]);
  EXPECT_EQ(root["scene_model"]["octomap_margin_below_m"].as<double>(), 0.02);
}

TEST(Cli, UnknownProfileExitsWith2NamingTheKnownOnes) {
  for (const char* sub : {"run", "demo", "eval", "config"}) {
    Process p({kNextview, sub, "--profile", "explor"});
    EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2) << sub;
    EXPECT_NE(p.Stderr().find("--profile: unknown profile 'explor'; known profiles: explore, paper"), std::string::npos)
        << sub << ": " << p.Stderr();
  }
}

TEST(Cli, ExploreProfileGivesThePlannerTheDemosSevenValuesAndNothingElse) {
  const YAML::Node plain = EffectiveConfig({});
  const YAML::Node explore = EffectiveConfig({"--profile", "explore"});
  ASSERT_TRUE(plain.IsMap() && explore.IsMap());
  for (const auto& [key, text] : kExplorePlanner) {
    ASSERT_TRUE(explore["planner"][key]) << key;
    EXPECT_EQ(explore["planner"][key].as<std::string>(), text) << key;
    EXPECT_NE(plain["planner"][key].as<std::string>(), text) << key << " is the explore value by default";
  }
  for (const auto& section : plain) {
    const auto name = section.first.as<std::string>();
    for (const auto& option : section.second) {
      const auto key = option.first.as<std::string>();
      if (name == "planner" && kExplorePlanner.count(key)) continue;
      EXPECT_EQ(YAML::Dump(explore[name][key]), YAML::Dump(option.second)) << name << "." << key;
    }
  }
}

TEST(Cli, PaperProfileIsThePlannersDefaults) {
  EXPECT_EQ(YAML::Dump(EffectiveConfig({"--profile", "paper"})), YAML::Dump(EffectiveConfig({})));
}

TEST(Cli, ConfigFileAndSetGoOverTheProfile) {
  const std::string path = ::testing::TempDir() + "/profile_over_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << "planner: {exploration_weight: 100}\n";
  const YAML::Node root =
      EffectiveConfig({"--profile", "explore", "--config", path, "--set", "planner.tour_hedge=false"});
  EXPECT_EQ(root["planner"]["exploration_weight"].as<double>(), 100.0);
  EXPECT_FALSE(root["planner"]["tour_hedge"].as<bool>());
  EXPECT_EQ(root["planner"]["explore_until_m3"].as<double>(), 0.003);
  std::filesystem::remove(path);
}

TEST(Cli, RunListShowsTheProfilesAndTheValuesAProfileGives) {
  Process plain({kNextview, "run", "--list"});
  ASSERT_EQ(plain.Wait(std::chrono::seconds(10)), 0) << plain.Stderr();
  const std::string list = plain.Stdout();
  const auto profiles = list.find("profiles (--profile NAME):");
  ASSERT_NE(profiles, std::string::npos) << list;
  EXPECT_NE(list.find("  explore", profiles), std::string::npos) << list;
  EXPECT_NE(list.find("(deploy/config/explore.yaml)", profiles), std::string::npos) << list;
  EXPECT_NE(list.find("  paper", profiles), std::string::npos) << list;
  EXPECT_NE(list.find("  planner.exploration_weight = 0  "), std::string::npos) << list;
  Process explore({kNextview, "run", "--list", "--profile", "explore"});
  ASSERT_EQ(explore.Wait(std::chrono::seconds(10)), 0) << explore.Stderr();
  EXPECT_NE(explore.Stdout().find("values: profile explore\n"), std::string::npos) << explore.Stdout();
  EXPECT_NE(explore.Stdout().find("  planner.exploration_weight = 2000  "), std::string::npos) << explore.Stdout();
  EXPECT_NE(explore.Stdout().find("  planner.tour_hedge = true\n"), std::string::npos) << explore.Stdout();
}

TEST(Cli, LaunchFilesProfileReachesEveryProcessAndTheCommandLineOverridesIt) {
  const std::string path = ::testing::TempDir() + "/profile_launch_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << "profile: explore\nhosts:\n  a: {components: [planner, camera]}\n";
  const auto count = [](const std::string& text, const std::string& needle) {
    int n = 0;
    for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
    return n;
  };
  Process file_profile({kNextview, "launch", path, "--host", "a", "--dry-run", "--config-dir", "/tmp/x"});
  ASSERT_EQ(file_profile.Wait(std::chrono::seconds(10)), 0) << file_profile.Stderr();
  EXPECT_EQ(count(file_profile.Stdout(), "exploration_weight: 2000"), 2) << file_profile.Stdout();
  Process paper(
      {kNextview, "launch", path, "--host", "a", "--dry-run", "--config-dir", "/tmp/x", "--profile", "paper"});
  ASSERT_EQ(paper.Wait(std::chrono::seconds(10)), 0) << paper.Stderr();
  EXPECT_EQ(count(paper.Stdout(), "exploration_weight: 0"), 2) << paper.Stdout();
  std::ofstream(path) << "profile: nope\nhosts:\n  a: {components: [planner]}\n";
  Process unknown({kNextview, "launch", path, "--host", "a", "--dry-run"});
  EXPECT_EQ(unknown.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(unknown.Stderr().find(path + ": profile: unknown profile 'nope'"), std::string::npos) << unknown.Stderr();
  std::filesystem::remove(path);
}

// --no-explore, as command lines said it before there were profiles, is --profile paper: the
// evaluation records the profile in settings.txt (before it runs anything) and refuses to mix.
TEST(Cli, NoExploreIsTheProfilePaperAndEvalRecordsTheProfile) {
  const std::string dir = ::testing::TempDir() + "/eval_profile_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  const std::vector<std::string> eval{kNextview, "eval", "--scenes", "1", "--strategies", "greedy",
                                      "--jobs",  "1",    "--out",    dir, "--set",        Domain(218)};
  const auto with = [&](std::vector<std::string> extra) {
    auto argv = eval;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  {
    Process first(with({"--no-explore"}));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!std::filesystem::exists(dir + "/settings.txt") && std::chrono::steady_clock::now() < deadline &&
           !first.Wait(std::chrono::milliseconds(100)).has_value()) {
    }
    first.Signal(SIGINT);
    first.Wait(std::chrono::seconds(10));
  }
  std::ifstream file(dir + "/settings.txt");
  const std::string settings((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_NE(settings.find("\neval.profile=paper\n"), std::string::npos) << settings;
  EXPECT_NE(settings.find("\nplanner.exploration_weight=0\n"), std::string::npos) << settings;
  Process explore(with({"--profile", "explore"}));
  EXPECT_EQ(explore.Wait(std::chrono::seconds(60)), 2) << explore.Stderr();
  EXPECT_NE(explore.Stderr().find("was eval.profile=paper"), std::string::npos) << explore.Stderr();
  EXPECT_NE(explore.Stderr().find("now eval.profile=explore"), std::string::npos) << explore.Stderr();
  EXPECT_NE(explore.Stderr().find("now planner.exploration_weight=2000"), std::string::npos) << explore.Stderr();
  Process both(with({"--no-explore", "--profile", "paper"}));
  EXPECT_EQ(both.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(both.Stderr().find("--no-explore"), std::string::npos) << both.Stderr();
  std::filesystem::remove_all(dir);
}

class CleanShutdown : public ::testing::TestWithParam<int> {};

TEST_P(CleanShutdown, WithinOneSecondOfTheSignal) {
  const int signal = GetParam();
  Process p({kNextview, "run", "echo", "ping", "--set", Domain(signal == SIGINT ? 211 : 212), "--set",
             "ping.payload_bytes=1024"});
  // Running: both composed components work (the ping loop is busy when the signal comes).
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_FALSE(p.Wait(std::chrono::milliseconds(0)).has_value()) << p.Stderr();
  const auto sent = std::chrono::steady_clock::now();
  p.Signal(signal);
  const auto code = p.Wait(std::chrono::seconds(5));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << p.Stderr();
  EXPECT_LT(seconds, 1.0);
  EXPECT_NE(p.Stderr().find("stopped"), std::string::npos) << p.Stderr();
}

INSTANTIATE_TEST_SUITE_P(Signals, CleanShutdown, ::testing::Values(SIGINT, SIGTERM),
                         [](const auto& param_info) { return param_info.param == SIGINT ? "SIGINT" : "SIGTERM"; });

TEST(Cli, ComposedComponentsExchangeMessagesAndFinish) {
  Process p({kNextview, "run", "ping", "echo", "--set", Domain(213), "--set", "ping.count=50", "--set",
             "ping.payload_bytes=4096"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(30)), 0) << p.Stderr();
}

TEST(Cli, PingWithoutEchoFailsWithAClearMessage) {
  Process p({kNextview, "run", "ping", "--set", Domain(214), "--set", "ping.wait_for_echo_ms=500"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(30)), 1);
  EXPECT_NE(p.Stderr().find("no echo component answered"), std::string::npos) << p.Stderr();
}

TEST(Cli, ComponentsInTwoProcessesTalk) {
  Process echo({kNextview, "run", "echo", "--set", Domain(215)});
  Process ping({kNextview, "run", "ping", "--set", Domain(215), "--set", "ping.count=20"});
  EXPECT_EQ(ping.Wait(std::chrono::seconds(30)), 0) << ping.Stderr();
  echo.Signal(SIGINT);
  EXPECT_EQ(echo.Wait(std::chrono::seconds(5)), 0) << echo.Stderr();
}

TEST(Cli, TopicsListsWhatARunningComponentOffers) {
  Process echo({kNextview, "run", "echo", "--set", Domain(216)});
  Process topics({kNextview, "topics", "--wait-s", "2", "--set", Domain(216)});
  ASSERT_EQ(topics.Wait(std::chrono::seconds(20)), 0) << topics.Stderr();
  const std::string out = topics.Stdout();
  EXPECT_NE(out.find("/nextview/ping"), std::string::npos) << out;
  EXPECT_NE(out.find("sensor_msgs/msg/Image"), std::string::npos) << out;
  EXPECT_NE(out.find("/nextview/status"), std::string::npos) << out;
  EXPECT_NE(out.find("nextview_msgs/msg/ComponentStatus"), std::string::npos) << out;
}

TEST(Cli, HeartbeatReportsCountersOnTheStatusTopic) {
  Process echo({kNextview, "run", "echo", "--set", Domain(217)});
  dds::Participant participant(DomainConfig(217), "status_listener");
  dds::Reader<nextview_msgs::msg::ComponentStatus> status(participant, "nextview/status", dds::Qos::Status());
  const auto heartbeat = status.WaitTakeOne(std::chrono::seconds(10));
  ASSERT_TRUE(heartbeat.has_value()) << echo.Stderr();
  EXPECT_EQ(heartbeat->component_name(), "echo");
  EXPECT_EQ(heartbeat->state(), nextview_msgs::msg::ComponentStatus_Constants::STATE_RUNNING);
  bool has_echoed = false;
  for (const auto& c : heartbeat->counters()) has_echoed |= c.name() == "echoed";
  EXPECT_TRUE(has_echoed);
}

}  // namespace
}  // namespace nextview::test
