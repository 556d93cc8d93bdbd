// The nextview executable as a user meets it: exit codes and messages for bad input, clean
// shutdown on signals, composition, discovery and heartbeats across processes.
#include "common/dds/endpoint.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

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
  for (const char* sub : {"run", "topics", "demo", "record", "replay"}) {  // db build takes no --config
    Process p({kNextview, sub, "--help"});
    EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 0) << sub;
    EXPECT_NE(p.Stdout().find("--config"), std::string::npos) << sub << ": " << p.Stdout();
  }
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
