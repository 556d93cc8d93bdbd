// A robot nobody here wrote, on another DDS implementation: the Cyclone DDS program
// tests/interop/cyclone/robot_peer.c (its own IDL, ROS 2's type names) takes goals from our
// Fast DDS writer on nextview/goal_pose and moves the camera, its pose read by our reader on
// /tf. These tests check the robot itself, so that the loop test's robot can be trusted.
// DDS domains 226-228.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <functional>

#include "common/dds/endpoint.hpp"
#include "dds_test_util.hpp"
#include "nextview_msgs/msg/MoveResult.h"
#include "process.hpp"
#include "robot_peer.hpp"

namespace nextview::test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr double kTfPeriodS = 0.02;  // the robot's 50 Hz
constexpr double kSpeedMPerS = 0.3;  // its top linear speed

double WallClockS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = p;
  return X;
}

double Angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }

bool IsAt(const CameraOnTf& c, const Eigen::Isometry3d& X, double tolerance) {
  const Eigen::Quaterniond q(X.rotation());
  return (c.p_world_camera - X.translation()).norm() <= tolerance && Angle(c.q_world_camera, q) <= tolerance;
}

/// The robot on its own domain, with our goal writer and /tf reader matched to it.
struct Rig {
  Rig(int domain, const Eigen::Isometry3d& X_world_start, bool move_result = false)
      : peer(RobotPeerArgv(domain, X_world_start, 120.0, move_result)),
        participant(DomainConfig(domain), "cyclone_robot_test"),
        goals(participant, "nextview/goal_pose", dds::Qos::Default().KeepLast(1)),
        tf(participant, "tf", dds::Qos::Default().KeepLast(100)),
        move_results(participant, "nextview/move_result", dds::Qos::Default().KeepLast(10)) {}

  /// Both links matched and the first pose in. @return false, and why, when not in 20 s.
  ::testing::AssertionResult Ready() {
    if (!goals.WaitForMatched(1, seconds(20)) || !tf.WaitForMatched(1, seconds(20)))
      return ::testing::AssertionFailure() << "the robot did not match in 20 s:\n" << peer.Stdout() << peer.Stderr();
    if (Collect(seconds(5), [](const CameraOnTf&) { return true; }).empty())
      return ::testing::AssertionFailure() << "no /tf from the robot in 5 s:\n" << peer.Stdout() << peer.Stderr();
    return ::testing::AssertionSuccess();
  }

  /// The camera poses on /tf, until `done` holds for one or `timeout` passes.
  std::vector<CameraOnTf> Collect(milliseconds timeout, const std::function<bool(const CameraOnTf&)>& done) {
    std::vector<CameraOnTf> poses;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    tf2_msgs::msg::TFMessage message;
    while (std::chrono::steady_clock::now() < deadline) {
      if (!tf.WaitTakeOne(message, milliseconds(100))) continue;
      for (const auto& pose : CameraPoses(message)) {
        poses.push_back(pose);
        if (done(pose)) return poses;
      }
    }
    return poses;
  }
  std::vector<CameraOnTf> CollectFor(milliseconds duration) {
    return Collect(duration, [](const CameraOnTf&) { return false; });
  }

  Process peer;
  dds::Participant participant;
  dds::Writer<geometry_msgs::msg::PoseStamped> goals;
  dds::Reader<tf2_msgs::msg::TFMessage> tf;
  dds::Reader<nextview_msgs::msg::MoveResult> move_results;
};

/// What every /tf sample of the robot must be: the one transform world -> camera_left_optical,
/// stamped with the wall clock, stamps increasing.
void ExpectWellFormedTf(const std::vector<CameraOnTf>& poses) {
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].frame_id, "world");
    EXPECT_EQ(poses[i].child_frame_id, "camera_left_optical");
    EXPECT_NEAR(poses[i].stamp_s, poses[i].received_s, 1.0) << "stamp not the wall clock";
    EXPECT_NEAR(poses[i].q_world_camera.norm(), 1.0, 1e-9);
    if (i > 0) {
      EXPECT_GT(poses[i].stamp_s, poses[i - 1].stamp_s) << "sample " << i;
    }
  }
}

TEST(CycloneRobot, MovesToAGoalOverASecondOrMoreAndHoldsItExactly) {
  const Eigen::Vector3d p_start(0.55, -0.35, 0.6);
  const Eigen::Quaterniond q_start(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  const Eigen::Isometry3d X_start = Pose(p_start, q_start);
  // 0.4 m and 0.6 rad: 0.4 / 0.3 m/s sets the move's time, 1.33 s.
  const Eigen::Isometry3d X_goal =
      Pose(p_start + Eigen::Vector3d(0.24, -0.32, 0.0), q_start * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()));
  Rig rig(226, X_start);
  ASSERT_TRUE(rig.Ready());

  const auto before = rig.CollectFor(milliseconds(500));
  ASSERT_GE(before.size(), 10u) << "no 50 Hz /tf";
  for (const auto& pose : before) ASSERT_TRUE(IsAt(pose, X_start, 1e-9)) << "moved without a goal";

  const double sent_s = WallClockS();
  ASSERT_TRUE(rig.goals.Write(GoalPose(X_goal, std::chrono::system_clock::now())));
  bool arrived = false;
  double arrived_s = 0;
  auto poses = rig.Collect(seconds(8), [&](const CameraOnTf& pose) {
    if (!arrived && IsAt(pose, X_goal, 1e-6)) arrived = true, arrived_s = pose.stamp_s;
    return arrived && pose.stamp_s > arrived_s + 0.5;  // and half a second held there
  });
  ASSERT_TRUE(arrived) << "not at the goal in 8 s; robot:\n" << rig.peer.Stdout() << rig.peer.Stderr();
  poses.insert(poses.begin(), before.begin(), before.end());
  ExpectWellFormedTf(poses);

  // Start, then poses between, then the goal and nothing else.
  std::vector<CameraOnTf> between;
  std::size_t i = 0;
  while (i < poses.size() && IsAt(poses[i], X_start, 1e-9)) ++i;
  while (i < poses.size() && !IsAt(poses[i], X_goal, 1e-6)) between.push_back(poses[i++]);
  for (; i < poses.size(); ++i) EXPECT_TRUE(IsAt(poses[i], X_goal, 1e-6)) << "left the goal at sample " << i;
  EXPECT_LT(arrived_s - sent_s, 1.33 + 1.0) << "the move took too long";

  // The poses between: over a second or more, along the straight line and the shortest arc, the
  // position's and the rotation's progress the same.
  ASSERT_GE(between.size(), 25u) << "too few intermediate poses";
  EXPECT_GE(between.back().stamp_s - between.front().stamp_s, 1.0) << "the move took under a second";
  const Eigen::Vector3d d = X_goal.translation() - p_start;
  const Eigen::Quaterniond q_goal(X_goal.rotation());
  const double angle = Angle(q_start, q_goal);
  double last_progress = 0;
  for (const auto& pose : between) {
    const Eigen::Vector3d from_start = pose.p_world_camera - p_start;
    const double progress = from_start.dot(d) / d.squaredNorm();
    EXPECT_NEAR((from_start - progress * d).norm(), 0.0, 1e-9) << "off the straight line";
    EXPECT_GT(progress, 0.0);
    EXPECT_LT(progress, 1.0);
    EXPECT_GE(progress, last_progress) << "went back";
    last_progress = progress;
    const double turned = Angle(q_start, pose.q_world_camera);
    EXPECT_NEAR(turned + Angle(pose.q_world_camera, q_goal), angle, 1e-6) << "off the shortest arc";
    EXPECT_NEAR(turned / angle, progress, 1e-6) << "rotation and position out of step";
  }

  // It answers only with its pose: no MoveResult writer without --move-result.
  EXPECT_EQ(rig.move_results.Matched(), 0u);
  EXPECT_FALSE(rig.move_results.TakeOne().has_value());
  const std::string out = rig.peer.Stdout();
  EXPECT_NE(out.find("goal 1 "), std::string::npos) << out;
  EXPECT_NE(out.find("arrived at goal 1 "), std::string::npos) << out;

  rig.peer.Signal(SIGTERM);
  EXPECT_EQ(rig.peer.Wait(seconds(10)), 0) << rig.peer.Stdout() << rig.peer.Stderr();
  EXPECT_NE(rig.peer.Stdout().find("stopped by signal"), std::string::npos) << rig.peer.Stdout();
}

TEST(CycloneRobot, ANewGoalDuringAMoveStartsFromWhereTheCameraIs) {
  const Eigen::Vector3d p_start(-0.5, 0.4, 0.7);
  const Eigen::Quaterniond q_start(Eigen::AngleAxisd(-1.0, Eigen::Vector3d(0.1, 0.9, -0.2).normalized()));
  const Eigen::Isometry3d X_start = Pose(p_start, q_start);
  const Eigen::Isometry3d X_first = Pose(p_start + Eigen::Vector3d(0.6, 0.0, 0.0), q_start);  // 2 s
  const Eigen::Isometry3d X_second =
      Pose(p_start + Eigen::Vector3d(0.2, 0.3, -0.1), q_start * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  Rig rig(227, X_start);
  ASSERT_TRUE(rig.Ready());

  ASSERT_TRUE(rig.goals.Write(GoalPose(X_first, std::chrono::system_clock::now())));
  auto poses = rig.CollectFor(milliseconds(800));
  ASSERT_FALSE(poses.empty());
  ASSERT_FALSE(IsAt(poses.back(), X_start, 1e-9)) << "not moving 0.8 s after a goal";
  ASSERT_TRUE(rig.goals.Write(GoalPose(X_second, std::chrono::system_clock::now())));
  const auto rest = rig.Collect(seconds(8), [&](const CameraOnTf& pose) { return IsAt(pose, X_second, 1e-6); });
  poses.insert(poses.end(), rest.begin(), rest.end());
  ExpectWellFormedTf(poses);
  ASSERT_TRUE(IsAt(poses.back(), X_second, 1e-6)) << "not at the second goal; robot:\n" << rig.peer.Stdout();

  // No jump: from one sample to the next no faster than the robot moves.
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double step_m = (poses[i].p_world_camera - poses[i - 1].p_world_camera).norm();
    EXPECT_LE(step_m, kSpeedMPerS * (poses[i].stamp_s - poses[i - 1].stamp_s + kTfPeriodS) + 1e-3)
        << "jumped at sample " << i;
  }
  for (const auto& pose : poses) EXPECT_LT(pose.p_world_camera.x(), X_first.translation().x() - 0.1);
  const std::string out = rig.peer.Stdout();
  EXPECT_NE(out.find("goal 2 "), std::string::npos) << out;
  EXPECT_NE(out.find("while moving"), std::string::npos) << out;
  EXPECT_EQ(out.find("arrived at goal 1 "), std::string::npos) << out;
  EXPECT_NE(out.find("arrived at goal 2 "), std::string::npos) << out;
}

TEST(CycloneRobot, AnswersEachGoalOnMoveResultWhenAsked) {
  const Eigen::Isometry3d X_start = Pose(Eigen::Vector3d(0.1, 0.2, 0.5), Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5));
  Eigen::Isometry3d X_goal = X_start;
  X_goal.translation().z() += 0.1;  // a short move: the least time, 1 s
  Rig rig(228, X_start, /*move_result=*/true);
  ASSERT_TRUE(rig.Ready());
  ASSERT_TRUE(rig.move_results.WaitForMatched(1, seconds(20)));

  // A goal in another frame is refused, and the camera stays.
  auto elsewhere = GoalPose(X_goal, std::chrono::system_clock::now());
  elsewhere.header().frame_id("map");
  ASSERT_TRUE(rig.goals.Write(elsewhere));
  const auto refused = rig.move_results.WaitTakeOne(seconds(8));
  ASSERT_TRUE(refused.has_value()) << "no answer to a goal in frame map:\n" << rig.peer.Stdout();
  EXPECT_FALSE(refused->success());
  EXPECT_NE(refused->message().find("world"), std::string::npos) << refused->message();
  const auto stayed = rig.CollectFor(milliseconds(300));
  ASSERT_FALSE(stayed.empty());
  EXPECT_TRUE(IsAt(stayed.back(), X_start, 1e-9));

  const auto stamp = std::chrono::system_clock::now();
  const auto goal = GoalPose(X_goal, stamp);
  ASSERT_TRUE(rig.goals.Write(goal));
  const auto result = rig.move_results.WaitTakeOne(seconds(8));
  ASSERT_TRUE(result.has_value()) << "no MoveResult; robot:\n" << rig.peer.Stdout() << rig.peer.Stderr();
  EXPECT_TRUE(result->success());
  EXPECT_EQ(result->goal_sequence(), 0u);
  EXPECT_EQ(result->goal_stamp().sec(), goal.header().stamp().sec());
  EXPECT_EQ(result->goal_stamp().nanosec(), goal.header().stamp().nanosec());
  const double answered_s = result->header().stamp().sec() + 1e-9 * result->header().stamp().nanosec();
  EXPECT_GE(answered_s - std::chrono::duration<double>(stamp.time_since_epoch()).count(), 1.0)
      << "answered before a second's move";
  // Once it has answered, /tf shows the goal.
  const auto after = rig.CollectFor(milliseconds(300));
  ASSERT_FALSE(after.empty());
  EXPECT_TRUE(IsAt(after.back(), X_goal, 1e-6));
}

TEST(CycloneRobot, ExitsZeroAfterItsTimeoutAndOneOnABadCommandLine) {
  Process timed(RobotPeerArgv(228, Eigen::Isometry3d::Identity(), 1.0));
  EXPECT_EQ(timed.Wait(seconds(15)), 0) << timed.Stdout() << timed.Stderr();
  EXPECT_NE(timed.Stdout().find("timed out"), std::string::npos) << timed.Stdout();

  Process not_a_number({ROBOT_PEER, "228", "0", "0", "x", "0", "0", "0", "1"});
  EXPECT_EQ(not_a_number.Wait(seconds(15)), 1);
  Process no_rotation({ROBOT_PEER, "228", "0", "0", "0", "0", "0", "0", "0"});
  EXPECT_EQ(no_rotation.Wait(seconds(15)), 1);
  EXPECT_NE(no_rotation.Stderr().find("not a rotation"), std::string::npos) << no_rotation.Stderr();
}

}  // namespace
}  // namespace nextview::test
