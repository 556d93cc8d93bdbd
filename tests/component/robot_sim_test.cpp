// The robot simulator over real DDS domains 184-189 (in-process: one participant, the
// component's Run() on a thread), and its configuration errors through `nextview run`.
#include "components/robot_sim/robot_sim.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "common/sim/camera.hpp"
#include "common/sim/motion_noise.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"
#include "std_msgs/msg/Empty.h"

namespace nextview::robot_sim {
namespace {

using namespace std::chrono_literals;
using geometry_msgs::msg::PoseStamped;
using nextview_msgs::msg::MoveResult;
using tf2_msgs::msg::TFMessage;

const Eigen::Isometry3d& Viewpoint(int id) {
  static const std::vector<sim::Viewpoint> ring = sim::MakeViewpoints(sim::ViewpointConfig{});
  return ring[static_cast<std::size_t>(id - 1)].X_world_camera;
}

Eigen::Isometry3d FromTransform(const geometry_msgs::msg::Transform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(t.translation().x(), t.translation().y(), t.translation().z());
  X.linear() = Eigen::Quaterniond(t.rotation().w(), t.rotation().x(), t.rotation().y(), t.rotation().z())
                   .normalized()
                   .toRotationMatrix();
  return X;
}

double Seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }
bool SameStamp(const builtin_interfaces::msg::Time& a, const builtin_interfaces::msg::Time& b) {
  return a.sec() == b.sec() && a.nanosec() == b.nanosec();
}

PoseStamped Goal(const Eigen::Isometry3d& X_world_camera, std::int32_t stamp_sec, const std::string& frame = "world") {
  PoseStamped goal;
  goal.header().frame_id(frame);
  goal.header().stamp().sec(stamp_sec);
  goal.header().stamp().nanosec(123456789);
  const Eigen::Quaterniond q(X_world_camera.rotation());
  goal.pose().position().x(X_world_camera.translation().x());
  goal.pose().position().y(X_world_camera.translation().y());
  goal.pose().position().z(X_world_camera.translation().z());
  goal.pose().orientation().w(q.w());
  goal.pose().orientation().x(q.x());
  goal.pose().orientation().y(q.y());
  goal.pose().orientation().z(q.z());
  return goal;
}

/// The fast robot of these tests: the 6 -> 5 move takes 0.61 s.
YAML::Node FastRobot() {
  YAML::Node root;
  root["robot_sim"]["linear_speed_m_s"] = 1.0;
  root["robot_sim"]["angular_speed_rad_s"] = 2.0;
  return root;
}

/// One sample of tf: when it was stamped and where the flange was.
struct FlangeSample {
  double stamp_s;
  Eigen::Isometry3d X_world_flange;
};

/// A robot_sim with its Run() on a thread, a goal writer and readers of what it publishes.
struct Rig {
  Rig(int domain, const YAML::Node& root)
      : participant(test::DomainConfig(domain), "robot_sim_test"),
        root_(root),
        context{participant, root_},
        robot(std::make_unique<RobotSim>("robot_sim", context)),
        tf(participant, "tf", dds::Qos::Default().KeepLast(100)),
        results(participant, "nextview/move_result", dds::Qos::Default()),
        goals(participant, "nextview/goal_pose", dds::Qos::Default()) {
    EXPECT_TRUE(tf.WaitForMatched(1, 5s));
    EXPECT_TRUE(results.WaitForMatched(1, 5s));
    EXPECT_TRUE(goals.WaitForMatched(1, 5s));
    thread = std::thread([this] {
      try {
        robot->Run();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "robot_sim failed: " << e.what();
      }
    });
  }
  ~Rig() {
    robot->Stop();
    thread.join();
  }
  std::uint64_t Count(const std::string& counter) { return robot->status().Counter(counter).load(); }
  bool WaitCount(const std::string& counter, std::uint64_t n) {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (Count(counter) < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
  /// Takes every tf sample so far into `flange`.
  void TakeTf() {
    tf.TakeAll([this](const TFMessage& message, const auto&) {
      ASSERT_EQ(message.transforms().size(), 1u);
      const auto& t = message.transforms()[0];
      EXPECT_EQ(t.header().frame_id(), "world");
      EXPECT_EQ(t.child_frame_id(), "robot_flange");
      flange.push_back({Seconds(t.header().stamp()), FromTransform(t.transform())});
    });
  }
  /// The next move result (tf taken meanwhile), or nothing within `timeout`.
  std::optional<MoveResult> WaitResult(std::chrono::milliseconds timeout = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      TakeTf();
      if (auto result = results.TakeOne()) {
        TakeTf();
        return result;
      }
      std::this_thread::sleep_for(5ms);
    }
    return std::nullopt;
  }
  /// The latest flange pose on tf (waiting for one if none came yet).
  Eigen::Isometry3d LatestFlange() {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    const std::size_t before = flange.size();
    while (flange.size() == before && std::chrono::steady_clock::now() < deadline) {
      TakeTf();
      std::this_thread::sleep_for(5ms);
    }
    EXPECT_GT(flange.size(), before);
    return flange.empty() ? Eigen::Isometry3d::Identity() : flange.back().X_world_flange;
  }
  /// The hand-eye transform, read by a reader that joins after the robot started (latched).
  Eigen::Isometry3d StaticHandEye() {
    dds::Reader<TFMessage> tf_static(participant, "tf_static", dds::Qos::Latched());
    const auto message = tf_static.WaitTakeOne(10s);
    EXPECT_TRUE(message);
    if (!message) return Eigen::Isometry3d::Identity();
    EXPECT_EQ(message->transforms().size(), 1u);
    const auto& t = message->transforms().at(0);
    EXPECT_EQ(t.header().frame_id(), "robot_flange");
    EXPECT_EQ(t.child_frame_id(), "camera_left_optical");
    return FromTransform(t.transform());
  }

  dds::Participant participant;
  YAML::Node root_;
  component::Context context;
  std::unique_ptr<RobotSim> robot;
  dds::Reader<TFMessage> tf;
  dds::Reader<MoveResult> results;
  dds::Writer<PoseStamped> goals;
  std::vector<FlangeSample> flange;
  std::thread thread;
};

TEST(RobotSimComponent, MovesToTheGoalOverTimeOnTfAndAnswersWithTheGoalsStamp) {
  Rig rig(184, FastRobot());
  const Eigen::Isometry3d X_world_flange_start = rig.LatestFlange();
  const Eigen::Isometry3d X_flange_camera = rig.StaticHandEye();
  EXPECT_TRUE(X_flange_camera.isApprox(Eigen::Translation3d(0, 0, 0.05) * Eigen::Isometry3d::Identity(), 1e-12));
  EXPECT_TRUE((X_world_flange_start * X_flange_camera).isApprox(Viewpoint(6), 1e-9));  // the start is exact

  rig.flange.clear();
  rig.goals.Write(Goal(Viewpoint(5), 1234));
  const auto result = rig.WaitResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->success()) << result->message();
  EXPECT_TRUE(result->message().empty());
  EXPECT_EQ(result->goal_sequence(), 0u);
  EXPECT_EQ(result->goal_stamp().sec(), 1234);
  EXPECT_EQ(result->goal_stamp().nanosec(), 123456789u);

  // On the way: many poses strictly between the ends, in the table plane at the viewpoints'
  // height (the noise moves nothing in z).
  int between = 0;
  for (const auto& sample : rig.flange) {
    const Eigen::Vector3d p = (sample.X_world_flange * X_flange_camera).translation();
    EXPECT_NEAR(p.z(), Viewpoint(6).translation().z(), 1e-9);
    if ((p - Viewpoint(6).translation()).norm() > 0.05 && (p - Viewpoint(5).translation()).norm() > 0.05) ++between;
  }
  EXPECT_GE(between, 5);
  // It cannot have been faster than the speed limit allows.
  EXPECT_GE(rig.flange.back().stamp_s - rig.flange.front().stamp_s,
            0.9 * (Viewpoint(5).translation() - Viewpoint(6).translation()).norm() / 1.0);

  // It ends where the seeded transition noise puts it: within a few sigma of the goal, and
  // exactly the draw of motion_noise_seed 1.
  const Eigen::Isometry3d X_world_camera_end = rig.LatestFlange() * X_flange_camera;
  sim::MotionNoise noise(1, 0.0168, 0.019);
  EXPECT_TRUE(X_world_camera_end.isApprox(noise.Apply(Viewpoint(5)), 1e-9));
  EXPECT_LT((X_world_camera_end.translation() - Viewpoint(5).translation()).norm(), 5 * 0.0168);
  EXPECT_GT((X_world_camera_end.translation() - Viewpoint(5).translation()).norm(), 0.0);
  EXPECT_EQ(rig.Count("moves"), 1u);
  EXPECT_EQ(rig.Count("arrived"), 1u);
  EXPECT_EQ(rig.robot->status().errors_total(), 0u);
}

TEST(RobotSimComponent, ARefusedViewpointsGoalFailsAndTheRobotStays) {
  auto root = FastRobot();
  root["robot_sim"]["refuse_viewpoints"].push_back("3");
  // A turned and shifted hand-eye transform: tf and tf_static still compose to the camera.
  root["robot_sim"]["hand_eye_x_m"] = 0.01;
  root["robot_sim"]["hand_eye_y_m"] = -0.02;
  root["robot_sim"]["hand_eye_z_m"] = 0.08;
  root["robot_sim"]["hand_eye_roll_rad"] = 0.1;
  root["robot_sim"]["hand_eye_pitch_rad"] = -0.2;
  root["robot_sim"]["hand_eye_yaw_rad"] = 1.5;
  Rig rig(185, root);
  const Eigen::Isometry3d X_flange_camera = rig.StaticHandEye();
  EXPECT_TRUE(X_flange_camera.translation().isApprox(Eigen::Vector3d(0.01, -0.02, 0.08), 1e-12));
  const Eigen::Matrix3d R_flange_camera =
      (Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_TRUE(X_flange_camera.linear().isApprox(R_flange_camera, 1e-12));
  EXPECT_TRUE((rig.LatestFlange() * X_flange_camera).isApprox(Viewpoint(6), 1e-9));

  rig.goals.Write(Goal(Viewpoint(3), 77));
  const auto result = rig.WaitResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->success());
  EXPECT_NE(result->message().find("refused"), std::string::npos) << result->message();
  EXPECT_EQ(result->goal_stamp().sec(), 77);
  EXPECT_EQ(rig.Count("refused"), 1u);
  EXPECT_EQ(rig.Count("moves"), 0u);
  EXPECT_TRUE((rig.LatestFlange() * X_flange_camera).isApprox(Viewpoint(6), 1e-9));
}

TEST(RobotSimComponent, RejectsBadGoalsNamingTheFieldAnswersThemAndCarriesOn) {
  Rig rig(186, FastRobot());
  PoseStamped nan_goal = Goal(Viewpoint(5), 1);
  nan_goal.pose().position().y(NAN);
  PoseStamped long_quaternion = Goal(Viewpoint(5), 2);
  long_quaternion.pose().orientation().w(2.0);
  PoseStamped wrong_frame = Goal(Viewpoint(5), 3, "map");
  for (const PoseStamped* bad : {&nan_goal, &long_quaternion, &wrong_frame}) {
    rig.goals.Write(*bad);
    const auto result = rig.WaitResult();
    ASSERT_TRUE(result);
    EXPECT_FALSE(result->success());
    EXPECT_TRUE(SameStamp(result->goal_stamp(), bad->header().stamp()));
    EXPECT_EQ(result->message().rfind("rejected: ", 0), 0u) << result->message();
  }
  EXPECT_EQ(rig.Count("rejected.non_finite"), 1u);
  EXPECT_EQ(rig.Count("rejected.non_unit_quaternion"), 1u);
  EXPECT_EQ(rig.Count("rejected.wrong_frame"), 1u);
  EXPECT_EQ(rig.robot->status().errors_total(), 3u);
  EXPECT_NE(rig.robot->status().last_error().find("header.frame_id"), std::string::npos);
  EXPECT_EQ(rig.Count("moves"), 0u);

  rig.goals.Write(Goal(Viewpoint(5), 4));
  const auto result = rig.WaitResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->success());
  EXPECT_EQ(result->goal_stamp().sec(), 4);
}

TEST(RobotSimComponent, AStalledGoalIsNeverAnsweredUntilTheNextGoalPreemptsIt) {
  auto root = FastRobot();
  root["robot_sim"]["stall_viewpoints"].push_back("4");
  Rig rig(187, root);
  const Eigen::Isometry3d X_flange_camera = rig.StaticHandEye();
  rig.goals.Write(Goal(Viewpoint(4), 10));
  ASSERT_TRUE(rig.WaitCount("stalled", 1));
  // The whole move would take 1.13 s; three times that passes without an answer.
  EXPECT_FALSE(rig.WaitResult(3500ms));
  const Eigen::Vector3d p_halfway = 0.5 * (Viewpoint(6).translation() + Viewpoint(4).translation());
  EXPECT_LT(((rig.LatestFlange() * X_flange_camera).translation() - p_halfway).norm(), 3 * 0.0168);

  rig.goals.Write(Goal(Viewpoint(5), 11));
  const auto preempted = rig.WaitResult();
  ASSERT_TRUE(preempted);
  EXPECT_FALSE(preempted->success());
  EXPECT_EQ(preempted->message(), "preempted");
  EXPECT_EQ(preempted->goal_stamp().sec(), 10);
  const auto arrived = rig.WaitResult();
  ASSERT_TRUE(arrived);
  EXPECT_TRUE(arrived->success());
  EXPECT_EQ(arrived->goal_stamp().sec(), 11);
  EXPECT_EQ(rig.Count("preempted"), 1u);
}

TEST(RobotSimComponent, AResetStandsTheCameraAtTheStartViewpointAgain) {
  Rig rig(188, FastRobot());
  const Eigen::Isometry3d X_flange_camera = rig.StaticHandEye();
  rig.goals.Write(Goal(Viewpoint(5), 20));
  const auto arrived = rig.WaitResult();
  ASSERT_TRUE(arrived);
  EXPECT_TRUE(arrived->success());
  EXPECT_FALSE((rig.LatestFlange() * X_flange_camera).isApprox(Viewpoint(6), 1e-3));

  dds::Writer<std_msgs::msg::Empty> reset(rig.participant, component::kResetTopic, dds::Qos::Default());
  ASSERT_TRUE(reset.WaitForMatched(1, 5s));
  reset.Write(std_msgs::msg::Empty{});
  ASSERT_TRUE(rig.WaitCount("resets", 1));
  rig.flange.clear();
  EXPECT_TRUE((rig.LatestFlange() * X_flange_camera).isApprox(Viewpoint(6), 1e-9));
}

TEST(RobotSimProcess, AnUnknownViewpointIdExitsWithStatus2NamingTheField) {
  test::Process p({NEXTVIEW_BINARY, "run", "robot_sim", "--set", "dds.domain_id=189", "--set",
                   "robot_sim.refuse_viewpoints=[2, 9]"});
  const auto code = p.Wait(30s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2);
  EXPECT_NE(p.Stderr().find("robot_sim.refuse_viewpoints[1]: viewpoint 9 does not exist"), std::string::npos)
      << p.Stderr();
}

}  // namespace
}  // namespace nextview::robot_sim
