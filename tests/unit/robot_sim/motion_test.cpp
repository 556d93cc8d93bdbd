// The robot simulator's motion core: durations from the speed limits, the path between the
// ends, the seeded transition noise, refused, stalled and preempted goals.
#include "components/robot_sim/motion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/sim/camera.hpp"

namespace nextview::robot_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d Pose(const Eigen::Vector3d& p_world_m, double yaw_rad) {
  return Eigen::Translation3d(p_world_m) * Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
}

/// Viewpoints 6 and 5 of the default ring: the demo's first move.
const std::vector<sim::Viewpoint>& Ring() {
  static const std::vector<sim::Viewpoint> ring = sim::MakeViewpoints(sim::ViewpointConfig{});
  return ring;
}
const Eigen::Isometry3d& Viewpoint(int id) { return Ring()[static_cast<std::size_t>(id - 1)].X_world_camera; }

RobotMotionConfig Exact() {
  RobotMotionConfig config;
  config.noise_xy_sigma_m = 0.0;
  config.noise_yaw_sigma_rad = 0.0;
  return config;
}

bool Same(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return a.matrix() == b.matrix(); }

TEST(MoveDuration, IsTheLongerOfTranslationAndRotationAtTheirSpeeds) {
  const MotionLimits limits{0.25, 0.8};
  EXPECT_DOUBLE_EQ(MoveDuration(Pose({0, 0, 0}, 0), Pose({1, 0, 0}, 0), limits), 4.0);
  EXPECT_DOUBLE_EQ(MoveDuration(Pose({0, 0, 0}, 0), Pose({0, 0, 0}, 0.4), limits), 0.5);
  EXPECT_DOUBLE_EQ(MoveDuration(Pose({0, 0, 0}, 0), Pose({0.1, 0, 0}, 1.6), limits), 2.0);
  EXPECT_DOUBLE_EQ(MoveDuration(Pose({0, 0, 0}, 0), Pose({0.6, 0.8, 0}, 1.6), limits), 4.0);
  EXPECT_DOUBLE_EQ(MoveDuration(Pose({1, 2, 3}, 0.3), Pose({1, 2, 3}, 0.3), limits), 0.0);
}

TEST(RotationAngle, IsExactNearZeroAndPi) {
  EXPECT_NEAR(RotationAngle(Pose({0, 0, 0}, 0), Pose({0, 0, 0}, 1e-9)), 1e-9, 1e-20);
  EXPECT_NEAR(RotationAngle(Pose({0, 0, 0}, 0), Pose({0, 0, 0}, kPi)), kPi, 1e-12);
  // The shorter way round: 1.9 pi is 0.1 pi the other way.
  EXPECT_NEAR(RotationAngle(Pose({0, 0, 0}, 0), Pose({0, 0, 0}, 1.9 * kPi)), 0.1 * kPi, 1e-12);
}

TEST(InterpolatePose, MovesLinearlyAndTurnsAtAConstantRateAboutOneAxis) {
  const Eigen::Isometry3d& from = Viewpoint(6);
  const Eigen::Isometry3d& to = Viewpoint(5);
  EXPECT_TRUE(Same(InterpolatePose(from, to, 0.0), from));
  EXPECT_TRUE(Same(InterpolatePose(from, to, 1.0), to));
  EXPECT_TRUE(Same(InterpolatePose(from, to, -0.5), from));
  EXPECT_TRUE(Same(InterpolatePose(from, to, 1.5), to));
  const double angle_rad = RotationAngle(from, to);
  ASSERT_GT(angle_rad, 0.5);
  for (const double s : {0.1, 0.25, 0.5, 0.8, 0.99}) {
    const Eigen::Isometry3d X = InterpolatePose(from, to, s);
    EXPECT_TRUE(X.translation().isApprox((1 - s) * from.translation() + s * to.translation(), 1e-12)) << s;
    EXPECT_NEAR(RotationAngle(from, X), s * angle_rad, 1e-9) << s;
    EXPECT_NEAR(RotationAngle(X, to), (1 - s) * angle_rad, 1e-9) << s;
    EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
  }
}

TEST(RobotMotion, StartsExactlyAtTheStartPoseAndStandsThereWithoutAGoal) {
  RobotMotion motion(RobotMotionConfig{}, Viewpoint(6));
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(6)));
  EXPECT_FALSE(motion.Advance(100.0));
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(6)));
}

TEST(RobotMotion, PassesThroughTheStraightPathAndArrivesExactlyWithoutNoise) {
  RobotMotion motion(Exact(), Viewpoint(6));
  const CommandOutcome outcome = motion.Command(1, Viewpoint(5), 10.0);
  EXPECT_TRUE(outcome.answers.empty());
  ASSERT_TRUE(outcome.started);
  const double duration_s = outcome.started->duration_s;
  EXPECT_DOUBLE_EQ(duration_s, MoveDuration(Viewpoint(6), Viewpoint(5), MotionLimits{}));
  EXPECT_GT(duration_s, 1.0);
  for (const double s : {0.2, 0.5, 0.9}) {
    EXPECT_FALSE(motion.Advance(10.0 + s * duration_s));
    EXPECT_TRUE(motion.X_world_camera().isApprox(InterpolatePose(Viewpoint(6), Viewpoint(5), s), 1e-12)) << s;
  }
  const auto arrived = motion.Advance(10.0 + duration_s);
  ASSERT_TRUE(arrived);
  EXPECT_EQ(arrived->goal_id, 1u);
  EXPECT_EQ(arrived->result, GoalResult::kArrived);
  EXPECT_TRUE(arrived->success());
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(5)));
  EXPECT_FALSE(motion.move());
  EXPECT_FALSE(motion.Advance(20.0));  // answered once
}

TEST(RobotMotion, NeverExceedsEitherSpeedLimit) {
  RobotMotionConfig config;
  config.limits = {0.3, 0.5};
  RobotMotion motion(config, Viewpoint(6));
  const double duration_s = motion.Command(1, Viewpoint(3), 0.0).started->duration_s;
  const double dt_s = duration_s / 100;
  Eigen::Isometry3d X_before = motion.X_world_camera();
  for (int i = 1; i <= 100; ++i) {
    motion.Advance(i * dt_s);
    const Eigen::Isometry3d& X = motion.X_world_camera();
    EXPECT_LE((X.translation() - X_before.translation()).norm() / dt_s, 0.3 * (1 + 1e-9)) << i;
    EXPECT_LE(RotationAngle(X_before, X) / dt_s, 0.5 * (1 + 1e-9)) << i;
    X_before = X;
  }
}

TEST(RobotMotion, EndsOffTheGoalByTheSeededTransitionNoise) {
  RobotMotionConfig config;
  config.noise_seed = 42;
  RobotMotion a(config, Viewpoint(6)), b(config, Viewpoint(6));
  config.noise_seed = 43;
  RobotMotion other(config, Viewpoint(6));
  sim::MotionNoise noise(42, 0.0168, 0.019);
  for (const int id : {5, 4, 2}) {
    for (RobotMotion* motion : {&a, &b, &other}) {
      motion->Command(static_cast<std::uint64_t>(id), Viewpoint(id), 0.0);
      ASSERT_TRUE(motion->Advance(1000.0));
    }
    const Eigen::Isometry3d expected = noise.Apply(Viewpoint(id));
    EXPECT_TRUE(Same(a.X_world_camera(), expected)) << id;
    EXPECT_TRUE(Same(a.X_world_camera(), b.X_world_camera())) << id;
    EXPECT_FALSE(a.X_world_camera().isApprox(other.X_world_camera(), 1e-9)) << id;
    // The error is in the table plane and about the world z axis: the height and the optical
    // axis's elevation stay, and it is a few sigma at most.
    const Eigen::Vector3d d = a.X_world_camera().translation() - Viewpoint(id).translation();
    EXPECT_DOUBLE_EQ(d.z(), 0.0);
    EXPECT_GT(d.norm(), 0.0);
    EXPECT_LT(d.norm(), 5 * 0.0168);
    const Eigen::Matrix3d R = a.X_world_camera().linear() * Viewpoint(id).linear().transpose();
    EXPECT_NEAR(R(2, 2), 1.0, 1e-12);
    EXPECT_LT(RotationAngle(a.X_world_camera(), Viewpoint(id)), 5 * 0.019);
  }
}

TEST(RobotMotion, HeadsForTheNoisyEndSoTheCameraNeverJumps) {
  RobotMotion motion(RobotMotionConfig{}, Viewpoint(6));
  const Move move = *motion.Command(1, Viewpoint(5), 0.0).started;
  motion.Advance(move.duration_s * (1 - 1e-6));
  EXPECT_LT((motion.X_world_camera().translation() - move.X_world_camera_end.translation()).norm(), 1e-5);
  ASSERT_TRUE(motion.Advance(move.duration_s));
  EXPECT_TRUE(Same(motion.X_world_camera(), move.X_world_camera_end));
  EXPECT_DOUBLE_EQ(move.duration_s, MoveDuration(Viewpoint(6), move.X_world_camera_end, MotionLimits{}));
}

TEST(RobotMotion, AGoalWhereItStandsIsAnsweredAtOnceWithoutMovingOrNoise) {
  RobotMotionConfig config;
  config.noise_seed = 5;
  RobotMotion motion(config, Viewpoint(6));
  CommandOutcome outcome = motion.Command(1, Viewpoint(6), 0.0);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kAlreadyThere);
  EXPECT_TRUE(outcome.answers[0].success());
  EXPECT_FALSE(outcome.started);
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(6)));
  // No noise was drawn for it: the next move gets the seed's first draw.
  motion.Command(2, Viewpoint(5), 1.0);
  motion.Advance(100.0);
  sim::MotionNoise noise(5, 0.0168, 0.019);
  const Eigen::Isometry3d first_draw = noise.Apply(Viewpoint(5));
  EXPECT_TRUE(Same(motion.X_world_camera(), first_draw));
  // Again to where it stands (the goal, not the noisy pose): nothing moves.
  outcome = motion.Command(3, Viewpoint(5), 101.0);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kAlreadyThere);
  EXPECT_TRUE(Same(motion.X_world_camera(), first_draw));
}

TEST(RobotMotion, RefusesAConfiguredGoalWithinTheToleranceAndKeepsMoving) {
  RobotMotionConfig config = Exact();
  config.refused_goals = {Viewpoint(3)};
  RobotMotion motion(config, Viewpoint(6));
  const double duration_s = motion.Command(1, Viewpoint(5), 0.0).started->duration_s;
  const Eigen::Isometry3d near_3 = Eigen::Translation3d(0.0005, 0, 0) * Viewpoint(3);
  CommandOutcome outcome = motion.Command(2, near_3, 0.5 * duration_s);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].goal_id, 2u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kRefused);
  EXPECT_FALSE(outcome.answers[0].success());
  EXPECT_FALSE(outcome.answers[0].message.empty());
  EXPECT_FALSE(outcome.started);
  // The move in progress goes on and arrives.
  const auto arrived = motion.Advance(duration_s);
  ASSERT_TRUE(arrived);
  EXPECT_EQ(arrived->goal_id, 1u);
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(5)));
  // 5 mm off is another goal.
  outcome = motion.Command(3, Eigen::Translation3d(0.005, 0, 0) * Viewpoint(3), duration_s);
  EXPECT_TRUE(outcome.answers.empty());
  EXPECT_TRUE(outcome.started);
}

TEST(RobotMotion, AStalledGoalStopsHalfwayNeverAnswersAndIsPreempted) {
  RobotMotionConfig config = Exact();
  config.stalled_goals = {Viewpoint(4)};
  RobotMotion motion(config, Viewpoint(6));
  const CommandOutcome outcome = motion.Command(1, Viewpoint(4), 0.0);
  ASSERT_TRUE(outcome.started);
  EXPECT_TRUE(outcome.started->stalls);
  const double duration_s = outcome.started->duration_s;
  const Eigen::Isometry3d halfway = InterpolatePose(Viewpoint(6), Viewpoint(4), 0.5);
  EXPECT_FALSE(motion.Advance(0.25 * duration_s));
  EXPECT_TRUE(motion.X_world_camera().isApprox(InterpolatePose(Viewpoint(6), Viewpoint(4), 0.25), 1e-12));
  for (const double t_s : {duration_s, 10 * duration_s, 1e6}) {
    EXPECT_FALSE(motion.Advance(t_s));
    EXPECT_TRUE(motion.X_world_camera().isApprox(halfway, 1e-12));
  }
  EXPECT_TRUE(motion.move());
  // Only a new goal ends it.
  const CommandOutcome next = motion.Command(2, Viewpoint(6), 1e6);
  ASSERT_EQ(next.answers.size(), 1u);
  EXPECT_EQ(next.answers[0].goal_id, 1u);
  EXPECT_EQ(next.answers[0].result, GoalResult::kPreempted);
  ASSERT_TRUE(next.started);
  EXPECT_TRUE(next.started->X_world_camera_from.isApprox(halfway, 1e-12));
  EXPECT_FALSE(next.started->stalls);
  const auto arrived = motion.Advance(1e6 + next.started->duration_s);
  ASSERT_TRUE(arrived);
  EXPECT_EQ(arrived->goal_id, 2u);
}

TEST(RobotMotion, ANewGoalPreemptsTheMoveAndStartsFromWhereTheCameraIs) {
  RobotMotion motion(Exact(), Viewpoint(6));
  const double duration_s = motion.Command(1, Viewpoint(5), 0.0).started->duration_s;
  const Eigen::Isometry3d X_at_preemption = InterpolatePose(Viewpoint(6), Viewpoint(5), 0.4);
  const CommandOutcome outcome = motion.Command(2, Viewpoint(7), 0.4 * duration_s);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].goal_id, 1u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kPreempted);
  EXPECT_EQ(outcome.answers[0].message, "preempted");
  ASSERT_TRUE(outcome.started);
  EXPECT_TRUE(outcome.started->X_world_camera_from.isApprox(X_at_preemption, 1e-12));
  EXPECT_DOUBLE_EQ(outcome.started->start_s, 0.4 * duration_s);
  const auto arrived = motion.Advance(0.4 * duration_s + outcome.started->duration_s);
  ASSERT_TRUE(arrived);
  EXPECT_EQ(arrived->goal_id, 2u);
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(7)));
}

TEST(RobotMotion, AMoveThatArrivedBeforeTheNextGoalIsAnsweredAsArrived) {
  RobotMotion motion(Exact(), Viewpoint(6));
  const double duration_s = motion.Command(1, Viewpoint(5), 0.0).started->duration_s;
  const CommandOutcome outcome = motion.Command(2, Viewpoint(4), duration_s + 0.1);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].goal_id, 1u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kArrived);
  ASSERT_TRUE(outcome.started);
  EXPECT_TRUE(Same(outcome.started->X_world_camera_from, Viewpoint(5)));
}

TEST(RobotMotion, ResetStandsItExactlyAtTheStartAndDropsTheMoveUnanswered) {
  RobotMotion motion(RobotMotionConfig{}, Viewpoint(6));
  const double duration_s = motion.Command(1, Viewpoint(5), 0.0).started->duration_s;
  motion.Advance(0.5 * duration_s);
  motion.Reset(Viewpoint(6));
  EXPECT_TRUE(Same(motion.X_world_camera(), Viewpoint(6)));
  EXPECT_FALSE(motion.move());
  EXPECT_FALSE(motion.Advance(10 * duration_s));
  const CommandOutcome outcome = motion.Command(2, Viewpoint(6), 11 * duration_s);
  ASSERT_EQ(outcome.answers.size(), 1u);
  EXPECT_EQ(outcome.answers[0].result, GoalResult::kAlreadyThere);
}

TEST(CheckGoal, NamesTheFieldOfEachKindOfBadGoal) {
  const Eigen::Vector3d p(0.1, 0.2, 0.3);
  const Eigen::Vector4d q(1, 0, 0, 0);
  EXPECT_FALSE(CheckGoal("world", "world", p, q));
  EXPECT_FALSE(CheckGoal("world", "world", p, Eigen::Vector4d(1.0005, 0, 0, 0)));
  auto problem = CheckGoal("map", "world", p, q);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->kind, "wrong_frame");
  EXPECT_NE(problem->message.find("header.frame_id"), std::string::npos);
  EXPECT_NE(problem->message.find("'map'"), std::string::npos);
  problem = CheckGoal("world", "world", Eigen::Vector3d(0, NAN, 0), q);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->kind, "non_finite");
  EXPECT_NE(problem->message.find("pose.position.y"), std::string::npos);
  problem = CheckGoal("world", "world", p, Eigen::Vector4d(1, 0, INFINITY, 0));
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->kind, "non_finite");
  EXPECT_NE(problem->message.find("pose.orientation.y"), std::string::npos);
  problem = CheckGoal("world", "world", p, Eigen::Vector4d(0.5, 0, 0, 0));
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->kind, "non_unit_quaternion");
  EXPECT_NE(problem->message.find("pose.orientation"), std::string::npos);
  EXPECT_TRUE(CheckGoal("world", "world", p, Eigen::Vector4d(0, 0, 0, 0)));
}

}  // namespace
}  // namespace nextview::robot_sim
