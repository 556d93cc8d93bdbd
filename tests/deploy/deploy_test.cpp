// Deployment: launch descriptions, discovery-server clients, DDS Security.
// Live parts run real processes on loopback: `fastdds discovery` (Debian's fastdds-tools),
// `nextview run camera` secured with material from deploy/security/make-pki.sh.
// DDS domains 202-205.

#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config/config.hpp"
#include "common/dds/discovery_servers.hpp"
#include "common/dds/endpoint.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/security.hpp"
#include "components/nextview/launch.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "tests/support/process.hpp"

namespace nextview {
namespace {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
using std::chrono::milliseconds;
using std::chrono::seconds;

const fs::path kSource = NEXTVIEW_SOURCE_DIR;

YAML::Node Yaml(const std::string& text) { return YAML::Load(text); }

std::string ParseError(const std::string& text) {
  try {
    app::ParseLaunchFile(Yaml(text), "test.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

// ---- launch descriptions ---------------------------------------------------------------

TEST(LaunchFile, TheShippedThreeHostFilePlansEveryHost) {
  const auto file = app::LoadLaunchFile(kSource / "deploy/launch/three-hosts.yaml");
  ASSERT_EQ(file.hosts.size(), 3u);
  ASSERT_TRUE(file.discovery_server);
  const auto perception = app::PlanLaunch(file, "perception", {}, "/run/x", "/bin/nextview");
  ASSERT_EQ(perception.size(), 3u);  // the discovery server, recognizer, scene_model
  EXPECT_EQ(perception[0].name, "discovery_server");
  EXPECT_EQ(perception[0].argv,
            (std::vector<std::string>{"fastdds", "discovery", "-i", "0", "-l", "10.77.0.2", "-p", "11811"}));
  EXPECT_EQ(perception[1].argv,
            (std::vector<std::string>{"/bin/nextview", "run", "recognizer", "--config", "/run/x/recognizer.yaml"}));
  EXPECT_EQ(perception[2].name, "scene_model");
  EXPECT_EQ(perception[1].config["dds"]["discovery_servers"].as<std::string>(), "10.77.0.2:11811");
  EXPECT_FALSE(perception[1].config["camera"]["capture_at_start"].as<bool>());

  const auto planning = app::PlanLaunch(file, "planning", {"planner.workers=1", "dds.domain_id=7"}, "/run/x", "nv");
  ASSERT_EQ(planning.size(), 1u);                                                    // no server here
  EXPECT_EQ(planning[0].config["planner"]["workers"].as<int>(), 1);                  // --set beats the host's config
  EXPECT_EQ(planning[0].config["planner"]["strategy"].as<std::string>(), "greedy");  // the file's common config stays
  EXPECT_EQ(planning[0].config["dds"]["domain_id"].as<int>(), 7);
}

TEST(LaunchFile, ComposedHostIsOneProcessAndServerIdsShiftTheList) {
  const auto file = app::ParseLaunchFile(Yaml(R"(
discovery_server: {host: a, address: 127.0.0.1, port: 12000, id: 2}
hosts:
  a: {components: [recognizer, scene_model], compose: true}
  b: {components: [planner], config: {dds: {discovery_servers: "10.0.0.9:1"}}}
)"),
                                         "t.yaml");
  const auto a = app::PlanLaunch(file, "a", {}, "/c", "nv");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].name, "recognizer+scene_model");
  EXPECT_EQ(a[1].argv, (std::vector<std::string>{"nv", "run", "recognizer", "scene_model", "--config",
                                                 "/c/recognizer+scene_model.yaml"}));
  EXPECT_EQ(a[1].config["dds"]["discovery_servers"].as<std::string>(), ";;127.0.0.1:12000");
  // A host's own discovery_servers is kept.
  EXPECT_EQ(app::PlanLaunch(file, "b", {}, "/c", "nv")[0].config["dds"]["discovery_servers"].as<std::string>(),
            "10.0.0.9:1");
}

TEST(LaunchFile, MistakesNameTheField) {
  EXPECT_NE(ParseError("hosts: {a: {components: [camera, nosuch]}}")
                .find("test.yaml: hosts.a.components[1]: unknown component 'nosuch'"),
            std::string::npos);
  EXPECT_NE(ParseError("hosts: {a: {components: [camera]}, b: {components: [camera]}}")
                .find("'camera' already runs on host a"),
            std::string::npos);
  EXPECT_NE(ParseError("hosts: {a: {components: [camera], extra: 1}}").find("hosts.a.extra: unknown key"),
            std::string::npos);
  EXPECT_NE(ParseError("hosts: {a: {components: []}}").find("hosts.a.components: must list at least one component"),
            std::string::npos);
  EXPECT_NE(ParseError("discovery_server: {host: z, address: 1.2.3.4}\nhosts: {a: {components: [camera]}}")
                .find("discovery_server.host: 'z' is not one of the hosts"),
            std::string::npos);
  EXPECT_NE(ParseError("discovery_server: {host: a, address: 1.2.3.4, port: 0}\nhosts: {a: {components: [camera]}}")
                .find("discovery_server.port"),
            std::string::npos);
  EXPECT_NE(ParseError("hosts: {a: {components: [camera], compose: maybe}}").find("hosts.a.compose"),
            std::string::npos);
  EXPECT_NE(ParseError("hosts: 3").find("hosts: must map host names"), std::string::npos);
  EXPECT_NE(ParseError("- a").find("a launch file is a YAML map"), std::string::npos);

  const auto file = app::ParseLaunchFile(Yaml("hosts: {a: {components: [camera]}}"), "t.yaml");
  try {
    app::PlanLaunch(file, "b", {}, "/c", "nv");
    FAIL() << "unknown host accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'b' is not a host of t.yaml (hosts: a)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(app::PlanLaunch(file, "a", {"dds.discovery_servers=nowhere"}, "/c", "nv"), config::ConfigError);

  // Fast DDS 2.9 cannot secure discovery-server traffic: refused with the reason.
  const auto shipped = app::LoadLaunchFile(kSource / "deploy/launch/three-hosts.yaml");
  try {
    app::PlanLaunch(shipped, "sensor", {"dds.security_dir=/etc/nextview/security"}, "/c", "nv");
    FAIL() << "discovery server with security accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be combined with dds.security_dir"), std::string::npos) << e.what();
  }
  const auto secure = app::LoadLaunchFile(kSource / "deploy/launch/three-hosts-secure.yaml");
  EXPECT_FALSE(secure.discovery_server);
  EXPECT_EQ(app::PlanLaunch(secure, "perception", {}, "/c", "nv").size(), 2u);
}

TEST(LaunchCli, DryRunPrintsTheProcessesAndAWrongHostExits2) {
  test::Process dry({NEXTVIEW_BINARY, "launch", (kSource / "deploy/launch/three-hosts.yaml").string(), "--host",
                     "perception", "--dry-run"});
  ASSERT_EQ(dry.Wait(seconds(30)), 0) << dry.Stderr();
  EXPECT_NE(dry.Stdout().find("discovery_server: fastdds discovery -i 0 -l 10.77.0.2 -p 11811"), std::string::npos)
      << dry.Stdout();
  EXPECT_NE(dry.Stdout().find("scene_model: "), std::string::npos);
  test::Process wrong(
      {NEXTVIEW_BINARY, "launch", (kSource / "deploy/launch/three-hosts.yaml").string(), "--host", "moon"});
  EXPECT_EQ(wrong.Wait(seconds(30)), 2);
  EXPECT_NE(wrong.Stderr().find("'moon' is not a host"), std::string::npos) << wrong.Stderr();
}

// ---- discovery servers -------------------------------------------------------------------

TEST(DiscoveryServers, ParsedAsRosDiscoveryServerIs) {
  const auto servers = dds::ParseDiscoveryServers("10.0.0.1:11811;;localhost:12000;192.168.1.5", "f");
  ASSERT_EQ(servers.size(), 3u);
  EXPECT_EQ(servers[0].id, 0);
  EXPECT_EQ(servers[1].id, 2);
  EXPECT_EQ(servers[1].address, "127.0.0.1");
  EXPECT_EQ(servers[1].port, 12000);
  EXPECT_EQ(servers[2].id, 3);
  EXPECT_EQ(servers[2].port, 11811);
  EXPECT_EQ(dds::ParseDiscoveryServers("1.2.3.4:5,6.7.8.9:10", "f").size(), 2u);
  EXPECT_THROW(dds::ParseDiscoveryServers("host.example:11811", "f"), config::ConfigError);
  EXPECT_THROW(dds::ParseDiscoveryServers("1.2.3.4:70000", "f"), config::ConfigError);
  EXPECT_THROW(dds::ParseDiscoveryServers("1.2.3.4:", "f"), config::ConfigError);
}

TEST(DiscoveryServers, ShippedClientProfileIsAClientOfServerZero) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file((kSource / "deploy/fastdds/discovery_client.xml").string()),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(factory->get_participant_qos_from_profile("nextview_discovery_client", qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  const auto& discovery = qos.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1u);
  // The same server our own option describes.
  fdds::DomainParticipantQos ours;
  dds::ApplyDiscoveryServers(dds::ParseDiscoveryServers("10.77.0.2:11811", "f"), false, ours);
  EXPECT_EQ(ours.wire_protocol().builtin.discovery_config.m_DiscoveryServers, discovery.m_DiscoveryServers);
}

// Two clients of a real `fastdds discovery` server on loopback exchange data; with the
// server gone before they start, they do not (so discovery really goes through it).
TEST(DiscoveryServers, ClientsFindEachOtherThroughTheFastddsServer) {
  const auto exchange = [](int domain) {
    dds::DdsConfig config;
    config.domain_id = domain;
    config.profiles_file.clear();
    config.participant_profile = "nextview_udp";
    config.discovery_servers = "127.0.0.1:21811";
    dds::Participant a(config, "nextview_ds_a"), b(config, "nextview_ds_b");
    dds::Writer<geometry_msgs::msg::PoseStamped> writer(a, "ds_test", dds::Qos::Latched());
    dds::Reader<geometry_msgs::msg::PoseStamped> reader(b, "ds_test", dds::Qos::Latched());
    geometry_msgs::msg::PoseStamped pose;
    pose.header().frame_id("through the server");
    writer.Write(pose);
    const auto got = reader.WaitTakeOne(seconds(8));
    return got && got->header().frame_id() == "through the server";
  };
  {
    test::Process server({"/usr/bin/fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", "21811"});
    EXPECT_TRUE(exchange(202));
    server.Signal(SIGINT);
    server.Wait(seconds(10));
  }
  EXPECT_FALSE(exchange(202)) << "data arrived without a discovery server: discovery did not go through it";
}

// ---- DDS Security ------------------------------------------------------------------------

/// Replaces the first `from` in `path` by `to` (a tampered signed document). @return found.
bool ReplaceInFile(const fs::path& path, const std::string& from, const std::string& to) {
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  std::string content = text.str();
  const auto at = content.find(from);
  if (at == std::string::npos) return false;
  content.replace(at, from.size(), to);
  std::ofstream(path, std::ios::trunc) << content;
  return true;
}

/// Security material made once per test binary by the shipped script (two unrelated PKIs).
class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("nextview_pki_" + std::to_string(getpid()));
    fs::remove_all(root_);
    for (const auto& [dir, extra] :
         {std::pair<std::string, std::string>{"good", "--identity limited::rt/nextview/status"}, {"foreign", ""}}) {
      const std::string command = "bash " + (kSource / "deploy/security/make-pki.sh").string() + " " +
                                  (root_ / dir).string() + " " + extra + " > " + (root_ / (dir + ".log")).string() +
                                  " 2>&1";
      fs::create_directories(root_);
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static dds::DdsConfig Secure(int domain, const std::string& dir, const std::string& identity) {
    dds::DdsConfig config;
    config.domain_id = domain;
    config.profiles_file.clear();
    config.security_dir = (root_ / dir).string();
    config.security_identity = identity;
    return config;
  }
  /// A copy of the good PKI with `edit` applied.
  static fs::path Copy(const std::string& name) {
    const auto dir = root_ / name;
    fs::remove_all(dir);
    fs::copy(root_ / "good", dir, fs::copy_options::recursive);
    return dir;
  }
  static std::string VerifyError(const dds::SecurityFiles& files) {
    try {
      dds::VerifySecurityFiles(files);
    } catch (const dds::DdsError& e) {
      return e.what();
    }
    return "";
  }
  static inline fs::path root_;
};

TEST_F(Security, ScriptMaterialVerifiesAndEveryComponentHasAnIdentity) {
  for (const auto* id : {"camera", "recognizer", "scene_model", "planner", "robot_sim", "foxglove_bridge", "observer",
                         "recorder", "replay", "loop", "limited"}) {
    EXPECT_EQ(VerifyError(dds::SecurityFilesFor(root_ / "good", id)), "") << id;
  }
  EXPECT_EQ(dds::DefaultSecurityIdentity("nextview_camera"), "camera");
  EXPECT_EQ(dds::DefaultSecurityIdentity("nextview_topics"), "observer");
  EXPECT_EQ(dds::DefaultSecurityIdentity("nextview_reset"), "observer");
  EXPECT_EQ(dds::DefaultSecurityIdentity("nextview_record"), "recorder");
}

TEST_F(Security, TamperedForeignOrMissingFilesAreNamed) {
  {
    const auto dir = Copy("tampered");
    ASSERT_TRUE(ReplaceInFile(dir / "identities/camera/permissions.p7s", "DENY", "ALLO"));
    const auto error = VerifyError(dds::SecurityFilesFor(dir, "camera"));
    EXPECT_NE(error.find("identities/camera/permissions.p7s: its signature does not verify"), std::string::npos)
        << error;
  }
  {
    auto files = dds::SecurityFilesFor(root_ / "good", "camera");
    files.identity_certificate = root_ / "foreign/identities/camera/cert.pem";
    files.private_key = root_ / "foreign/identities/camera/key.pem";
    const auto error = VerifyError(files);
    EXPECT_NE(error.find("not a valid certificate of the identity CA"), std::string::npos) << error;
  }
  {
    auto files = dds::SecurityFilesFor(root_ / "good", "camera");
    files.private_key = root_ / "good/identities/planner/key.pem";
    EXPECT_NE(VerifyError(files).find("does not belong to the certificate"), std::string::npos);
  }
  {
    auto files = dds::SecurityFilesFor(root_ / "good", "camera");
    files.governance = root_ / "foreign/governance.p7s";
    EXPECT_NE(VerifyError(files).find("governance.p7s: its signature does not verify"), std::string::npos);
  }
  EXPECT_NE(VerifyError(dds::SecurityFilesFor(root_ / "good", "stranger")).find("no identity 'stranger'"),
            std::string::npos);
}

TEST_F(Security, ComponentWithTamperedPermissionsRefusesToStart) {
  const auto dir = Copy("tampered_cli");
  ASSERT_TRUE(ReplaceInFile(dir / "identities/camera/permissions.p7s", "rt/camera/goto", "rt/camera/gone"));
  test::Process camera(
      {NEXTVIEW_BINARY, "run", "camera", "--set", "dds.domain_id=203", "--set", "dds.security_dir=" + dir.string()});
  const auto status = camera.Wait(seconds(60));
  ASSERT_TRUE(status);
  EXPECT_EQ(*status, 1);
  EXPECT_NE(camera.Stderr().find("permissions.p7s: its signature does not verify against the permissions CA"),
            std::string::npos)
      << camera.Stderr();
}

// A secured camera publishes its pose (latched). A reader with a valid identity and
// permission gets it; one without security, one with a foreign CA's certificate, and one
// with a valid certificate but no permission for the topic get nothing.
TEST_F(Security, OnlyAuthenticatedAndPermittedParticipantsSeeData) {
  const int domain = 204;
  test::Process camera({NEXTVIEW_BINARY, "run", "camera", "--set", "dds.domain_id=" + std::to_string(domain), "--set",
                        "dds.security_dir=" + (root_ / "good").string(), "--set", "camera.rate_hz=2"});

  dds::Participant observer(Secure(domain, "good", "observer"), "nextview_observer");
  dds::Reader<geometry_msgs::msg::PoseStamped> allowed(observer, "camera/pose", dds::Qos::Latched());
  ASSERT_TRUE(allowed.WaitTakeOne(seconds(60))) << "the permitted reader got no pose: " << camera.Stderr();

  dds::DdsConfig plain;
  plain.domain_id = domain;
  plain.profiles_file.clear();
  dds::Participant no_security(plain, "nextview_intruder");
  dds::Reader<geometry_msgs::msg::PoseStamped> unauthenticated(no_security, "camera/pose", dds::Qos::Latched());

  auto foreign_config = Secure(domain, "foreign", "observer");
  dds::Participant foreign(foreign_config, "nextview_foreign");
  dds::Reader<geometry_msgs::msg::PoseStamped> foreign_reader(foreign, "camera/pose", dds::Qos::Latched());

  dds::Participant limited(Secure(domain, "good", "limited"), "nextview_limited");
  bool limited_refused = false;
  std::unique_ptr<dds::Reader<geometry_msgs::msg::PoseStamped>> limited_reader;
  try {
    limited_reader =
        std::make_unique<dds::Reader<geometry_msgs::msg::PoseStamped>>(limited, "camera/pose", dds::Qos::Latched());
  } catch (const dds::DdsError&) {
    limited_refused = true;  // access control refuses the reader outright
  }

  // The camera keeps publishing its pose at 2 Hz; give the intruders 6 s of it.
  const auto until = std::chrono::steady_clock::now() + seconds(6);
  int allowed_count = 0, unauthenticated_count = 0, foreign_count = 0, limited_count = 0;
  while (std::chrono::steady_clock::now() < until) {
    allowed_count += static_cast<int>(allowed.TakeAll([](auto&, auto&) {}));
    unauthenticated_count += static_cast<int>(unauthenticated.TakeAll([](auto&, auto&) {}));
    foreign_count += static_cast<int>(foreign_reader.TakeAll([](auto&, auto&) {}));
    if (limited_reader) limited_count += static_cast<int>(limited_reader->TakeAll([](auto&, auto&) {}));
    std::this_thread::sleep_for(milliseconds(100));
  }
  std::cout << "secure camera/pose in 6 s: permitted " << allowed_count << ", unauthenticated " << unauthenticated_count
            << ", foreign CA " << foreign_count << ", no permission " << limited_count
            << (limited_refused ? " (reader refused at creation)" : "") << "\n";
  EXPECT_GT(allowed_count, 0);
  EXPECT_EQ(unauthenticated_count, 0);
  EXPECT_EQ(foreign_count, 0);
  EXPECT_EQ(limited_count, 0);
  EXPECT_EQ(unauthenticated.Matched(), 0u);
  EXPECT_EQ(foreign_reader.Matched(), 0u);
  camera.Signal(SIGINT);
  EXPECT_EQ(camera.Wait(seconds(20)), 0);
}

}  // namespace
}  // namespace nextview
