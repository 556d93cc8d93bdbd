// CameraPoseInput on a real DDS domain: transforms published as a robot's tf broadcasters do
// (static ones latched before the reader exists) give the camera's pose by stamp; a bad
// transform costs only itself; the PoseStamped source matches stamps within the tolerance.
#include "common/component/camera_pose_input.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

#include "common/convert/msg_convert.hpp"
#include "dds_test_util.hpp"

namespace nextview::test {
namespace {

using component::CameraPoseInput;
using component::CameraPoseInputConfig;
using geometry_msgs::msg::TransformStamped;
using tf2_msgs::msg::TFMessage;

constexpr std::int64_t kS = 1'000'000'000;
constexpr double kPi = 3.14159265358979323846;
constexpr auto kWait = std::chrono::seconds(10);

Eigen::Isometry3d Pose(double x, double y, double z, double angle_rad, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TransformStamped Transform(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                           const Eigen::Isometry3d& X_parent_child) {
  TransformStamped t;
  t.header().frame_id(parent);
  t.header().stamp().sec(static_cast<std::int32_t>(stamp_ns / kS));
  t.header().stamp().nanosec(static_cast<std::uint32_t>(stamp_ns % kS));
  t.child_frame_id(child);
  t.transform() = convert::ToTransformMsg(X_parent_child);
  return t;
}

double MaxDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

/// A CameraPoseInput whose loop runs on a thread of its own until Stop(); read the input only
/// after Stop() (the loop thread owns it while it runs).
struct Harness {
  Harness(int domain, const CameraPoseInputConfig& config)
      : participant(DomainConfig(domain), "pose_input_test"), input(participant, loop, status, config) {
    input.OnUpdate([this] { ++updates_seen_on_loop; });
    thread = std::thread([this] { loop.Run(); });
  }
  ~Harness() { Stop(); }
  /// Waits until `n` batches brought pose data. @return false on timeout.
  bool WaitForUpdates(std::uint64_t n) {
    auto& updates = status.Counter("pose_input.updates");
    const auto deadline = std::chrono::steady_clock::now() + kWait;
    while (updates.load() < n && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return updates.load() >= n;
  }
  void Stop() {
    if (!thread.joinable()) return;
    loop.Stop();
    thread.join();
  }

  dds::Participant participant;
  dds::WaitSetLoop loop;
  component::StatusReporter status{"pose_input_test"};
  CameraPoseInput input;
  std::uint64_t updates_seen_on_loop = 0;
  std::thread thread;
};

CameraPoseInputConfig TfConfig() {
  CameraPoseInputConfig config;
  config.source = "tf";
  config.tf_topic = UniqueTopic("tf");
  config.tf_static_topic = UniqueTopic("tf_static");
  return config;
}

TEST(CameraPoseInput, TransformsFromTfAndLatchedTfStaticGiveTheCameraPose) {
  const CameraPoseInputConfig config = TfConfig();
  dds::Participant robot(DomainConfig(207), "robot");
  dds::Writer<TFMessage> tf_static(robot, config.tf_static_topic, dds::Qos::Latched());
  dds::Writer<TFMessage> tf(robot, config.tf_topic, dds::Qos::Default().KeepLast(100));
  const Eigen::Isometry3d X_world_base = Pose(0.4, 0.1, 0.0, 0.2, {0, 0, 1});
  const Eigen::Isometry3d X_base_flange_100 = Pose(0.1, 0.2, 0.8, 1.1, {1, 2, 3});
  const Eigen::Isometry3d X_base_flange_101 = Pose(0.3, 0.2, 0.6, 1.1, {1, 2, 3});
  const Eigen::Isometry3d X_flange_camera = Pose(0.0, 0.05, 0.12, -kPi / 2, {1, 0, 0});
  TFMessage statics;
  statics.transforms().push_back(Transform("flange", "camera_left_optical", 0, X_flange_camera));
  ASSERT_TRUE(tf_static.Write(statics));  // before the reader exists: latched

  Harness harness(207, config);
  ASSERT_TRUE(tf.WaitForMatched(1, kWait));
  ASSERT_TRUE(harness.WaitForUpdates(1));  // the latched static transform
  TFMessage dynamic;
  dynamic.transforms().push_back(Transform("world", "base", 100 * kS, X_world_base));
  dynamic.transforms().push_back(Transform("base", "flange", 100 * kS, X_base_flange_100));
  ASSERT_TRUE(tf.Write(dynamic));
  ASSERT_TRUE(harness.WaitForUpdates(2));  // one at a time: samples taken together are one update
  dynamic.transforms().clear();
  dynamic.transforms().push_back(Transform("world", "base", 101 * kS, X_world_base));
  dynamic.transforms().push_back(Transform("base", "flange", 101 * kS, X_base_flange_101));
  ASSERT_TRUE(tf.Write(dynamic));
  ASSERT_TRUE(harness.WaitForUpdates(3));
  harness.Stop();

  std::string why;
  const auto X_world_camera = harness.input.At(100 * kS + kS / 2, &why);
  ASSERT_TRUE(X_world_camera) << why;
  const Eigen::Isometry3d X_base_flange_halfway = Pose(0.2, 0.2, 0.7, 1.1, {1, 2, 3});
  EXPECT_LT(MaxDifference(*X_world_camera, X_world_base * X_base_flange_halfway * X_flange_camera), 1e-9);
  const auto latest = harness.input.Latest();
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->second, 101 * kS);
  EXPECT_LT(MaxDifference(latest->first, X_world_base * X_base_flange_101 * X_flange_camera), 1e-9);
  EXPECT_FALSE(harness.input.At(102 * kS, &why));  // beyond the 50 ms tolerance
  EXPECT_NE(why.find("[camera_left_optical]"), std::string::npos) << why;
  EXPECT_EQ(harness.updates_seen_on_loop, 3u);
  EXPECT_EQ(harness.status.errors_total(), 0u);

  harness.input.Clear();  // a new episode: the dynamic transforms are gone
  EXPECT_FALSE(harness.input.At(100 * kS + kS / 2, &why));
}

TEST(CameraPoseInput, ABadTransformIsRejectedAndTheOthersOfItsMessageKept) {
  const CameraPoseInputConfig config = TfConfig();
  Harness harness(208, config);
  dds::Participant robot(DomainConfig(208), "robot");
  dds::Writer<TFMessage> tf(robot, config.tf_topic, dds::Qos::Default().KeepLast(100));
  ASSERT_TRUE(tf.WaitForMatched(1, kWait));
  const Eigen::Isometry3d X_world_base = Pose(0.4, 0.1, 0.0, 0.2, {0, 0, 1});
  const Eigen::Isometry3d X_base_camera = Pose(0.0, 0.0, 1.0, 0.7, {0, 1, 0});
  TFMessage message;
  message.transforms().push_back(Transform("world", "base", 100 * kS, X_world_base));
  message.transforms().push_back(Transform("base", "tool", 100 * kS, X_world_base));
  message.transforms()[1].transform().translation().y(std::numeric_limits<double>::quiet_NaN());
  message.transforms().push_back(Transform("base", "camera_left_optical", 100 * kS, X_base_camera));
  message.transforms().push_back(Transform("base", "tool", 100 * kS, X_world_base));
  message.transforms()[3].transform().rotation().w(2.0);

  ASSERT_TRUE(tf.Write(message));
  ASSERT_TRUE(harness.WaitForUpdates(1));
  harness.Stop();

  EXPECT_EQ(harness.status.Counter("rejected.bad_transform").load(), 2u);
  EXPECT_EQ(harness.status.errors_total(), 2u);
  EXPECT_NE(harness.status.last_error().find(config.tf_topic + ".transforms[3].transform.rotation: quaternion norm"),
            std::string::npos)
      << harness.status.last_error();
  std::string why;
  const auto X_world_camera = harness.input.At(100 * kS, &why);
  ASSERT_TRUE(X_world_camera) << why;
  EXPECT_LT(MaxDifference(*X_world_camera, X_world_base * X_base_camera), 1e-9);
}

TEST(CameraPoseInput, APoseTopicGivesThePoseOfTheNearestStampWithinTheTolerance) {
  CameraPoseInputConfig config;
  config.topic = UniqueTopic("camera_pose");
  Harness harness(209, config);
  dds::Participant camera(DomainConfig(209), "camera");
  dds::Writer<geometry_msgs::msg::PoseStamped> pose_writer(camera, config.topic, dds::Qos::Latched());
  ASSERT_TRUE(pose_writer.WaitForMatched(1, kWait));
  auto pose_at = [](std::int64_t stamp_ns, const Eigen::Isometry3d& X, const std::string& frame) {
    geometry_msgs::msg::PoseStamped msg;
    msg.header().frame_id(frame);
    msg.header().stamp().sec(static_cast<std::int32_t>(stamp_ns / kS));
    msg.header().stamp().nanosec(static_cast<std::uint32_t>(stamp_ns % kS));
    msg.pose() = convert::ToPoseMsg(X);
    return msg;
  };
  const Eigen::Isometry3d X_100 = Pose(1, 0, 1, 0.3, {0, 0, 1});
  const Eigen::Isometry3d X_101 = Pose(0, 1, 1, 0.9, {0, 0, 1});
  ASSERT_TRUE(pose_writer.Write(pose_at(100 * kS, X_100, "world")));
  ASSERT_TRUE(harness.WaitForUpdates(1));
  ASSERT_TRUE(pose_writer.Write(pose_at(101 * kS, X_101, "world")));
  ASSERT_TRUE(harness.WaitForUpdates(2));
  ASSERT_TRUE(pose_writer.Write(pose_at(102 * kS, X_101, "map")));
  ASSERT_TRUE(pose_writer.Write(pose_at(90 * kS, X_100, "world")));  // older than 101 s - cache_s
  auto& ignored = harness.status.Counter("pose_input.ignored");
  const auto deadline = std::chrono::steady_clock::now() + kWait;
  while ((harness.status.errors_total() < 1 || ignored.load() < 1) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  harness.Stop();

  std::string why;
  const auto exact = harness.input.At(100 * kS, &why);
  const auto near = harness.input.At(101 * kS - 40'000'000, &why);
  ASSERT_TRUE(exact && near) << why;
  EXPECT_LT(MaxDifference(*exact, X_100), 1e-9);
  EXPECT_LT(MaxDifference(*near, X_101), 1e-9);
  EXPECT_FALSE(harness.input.At(100 * kS + kS / 2, &why));
  EXPECT_NE(why.find("no " + config.topic + " within"), std::string::npos) << why;
  ASSERT_TRUE(harness.input.Latest());
  EXPECT_EQ(harness.input.Latest()->second, 101 * kS);
  EXPECT_EQ(harness.status.Counter("rejected.bad_pose").load(), 1u);
  EXPECT_EQ(ignored.load(), 1u);
  EXPECT_FALSE(harness.input.At(90 * kS, &why));
  EXPECT_NE(harness.status.last_error().find("\"map\" is not the world frame"), std::string::npos);
}

}  // namespace
}  // namespace nextview::test
