#pragma once
/// @file
/// The robot simulator's core, without DDS: a camera carried from pose to pose at bounded
/// linear and angular speed, ending off target by the seeded transition noise, with goals that
/// may be refused, stall, or be preempted by the next one. Time is the caller's: every call
/// takes `now_s`, seconds on one monotonic clock, so tests step it by hand.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/sim/motion_noise.hpp"

namespace nextview::robot_sim {

/// Speed limits of the camera's motion.
struct MotionLimits {
  double linear_speed_m_s{0.25};
  double angular_speed_rad_s{0.8};
};

/// Angle (rad, in [0, pi]) of the rotation that takes orientation a to orientation b.
double RotationAngle(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b);

/// How long a straight move takes (s): max(distance / linear speed, angle / angular speed), so
/// translation and rotation start and end together and neither exceeds its limit.
/// @pre both speeds > 0.
double MoveDuration(const Eigen::Isometry3d& X_world_from, const Eigen::Isometry3d& X_world_to,
                    const MotionLimits& limits);

/// The pose a fraction `s` (clamped to [0, 1]) along a straight move: position linear,
/// rotation slerp the shorter way. s = 0 and s = 1 give the ends exactly.
Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& X_world_from, const Eigen::Isometry3d& X_world_to, double s);

/// Why a goal cannot be used: `kind` counts it (rejected.<kind>), `message` names the field.
struct GoalProblem {
  std::string kind;
  std::string message;
};

/// Checks a goal as it came off the wire: its frame is `expected_frame`, every value is finite
/// and the quaternion (w, x, y, z) has unit norm within `tolerance`. @return nullopt when usable.
std::optional<GoalProblem> CheckGoal(const std::string& frame_id, const std::string& expected_frame,
                                     const Eigen::Vector3d& position, const Eigen::Vector4d& quaternion_wxyz,
                                     double tolerance = 1e-3);

struct RobotMotionConfig {
  MotionLimits limits;
  std::uint64_t noise_seed{1};
  /// Transition noise per move (paper V.C): world x and y (m), yaw about world z (rad).
  double noise_xy_sigma_m{0.0168};
  double noise_yaw_sigma_rad{0.019};
  /// Goals answered with a failure at once; the robot does not move for them.
  std::vector<Eigen::Isometry3d> refused_goals;
  /// Goals the robot sets off to, stops halfway to, and never answers (a hung controller).
  std::vector<Eigen::Isometry3d> stalled_goals;
  /// A goal is one of the listed poses within these (1 mm, 1 mrad: goals are viewpoint poses
  /// sent in float64, so a real match is exact and two viewpoints are centimetres apart).
  double match_tolerance_m{1e-3};
  double match_tolerance_rad{1e-3};
};

/// How a goal ended.
enum class GoalResult {
  kArrived,       ///< the camera stands at the goal (within the transition noise)
  kAlreadyThere,  ///< the robot stood at this goal already and did not move
  kRefused,       ///< a configured refused goal; the robot did not move for it
  kPreempted,     ///< a newer goal replaced it before it arrived
  kRejected,      ///< unusable as sent (see CheckGoal); never reaches RobotMotion
};

/// The answer to one goal.
struct GoalAnswer {
  std::uint64_t goal_id{0};
  GoalResult result{GoalResult::kArrived};
  /// Why, for a failure; empty for a success.
  std::string message;

  [[nodiscard]] bool success() const { return result == GoalResult::kArrived || result == GoalResult::kAlreadyThere; }
};

/// A move in progress.
struct Move {
  std::uint64_t goal_id{0};
  Eigen::Isometry3d X_world_camera_from{Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d X_world_camera_goal{Eigen::Isometry3d::Identity()};
  /// Where the move really ends: the goal with the transition noise.
  Eigen::Isometry3d X_world_camera_end{Eigen::Isometry3d::Identity()};
  double start_s{0.0};
  double duration_s{0.0};
  /// The robot stops halfway and never arrives.
  bool stalls{false};
};

/// What a new goal did.
struct CommandOutcome {
  /// Answered now, in order: a move that had arrived by now, a move this goal preempted, or
  /// this goal itself when it is refused or the robot already stands at it.
  std::vector<GoalAnswer> answers;
  /// The move this goal started, if it started one.
  std::optional<Move> started;
};

/// The simulated robot's motion. Not thread-safe: one caller (the node's loop thread).
class RobotMotion {
 public:
  /// The camera stands exactly at `X_world_camera_start`. @pre both speeds > 0.
  RobotMotion(RobotMotionConfig config, const Eigen::Isometry3d& X_world_camera_start);

  /// Takes goal `goal_id` at time `now_s`. A refused goal is answered with a failure and leaves
  /// a move in progress alone; a goal equal to the one the robot stands at (within 1e-12) is
  /// answered with success without moving or drawing noise; any other goal preempts the move
  /// in progress (answered "preempted") and starts from where the camera is at `now_s`.
  CommandOutcome Command(std::uint64_t goal_id, const Eigen::Isometry3d& X_world_camera_goal, double now_s);

  /// Brings the camera to where it is at `now_s`. @return the success of the goal that arrived
  /// by then, if one did.
  std::optional<GoalAnswer> Advance(double now_s);

  /// Puts the camera at `X_world_camera_start` exactly, standing, and drops the move in progress
  /// unanswered (a new episode: the goals of the last one are nobody's). The noise draws go on.
  void Reset(const Eigen::Isometry3d& X_world_camera_start);

  /// Where the camera really is (after the last Command or Advance).
  const Eigen::Isometry3d& X_world_camera() const { return X_world_camera_; }
  /// The move in progress (a stalled move stays in progress until preempted).
  const std::optional<Move>& move() const { return move_; }

 private:
  bool Listed(const std::vector<Eigen::Isometry3d>& poses, const Eigen::Isometry3d& X_world_camera_goal) const;

  RobotMotionConfig config_;
  sim::MotionNoise noise_;
  Eigen::Isometry3d X_world_camera_;
  /// The goal the robot stands at, as commanded (the start pose at first); none while moving.
  std::optional<Eigen::Isometry3d> X_world_camera_reached_goal_;
  std::optional<Move> move_;
};

}  // namespace nextview::robot_sim
