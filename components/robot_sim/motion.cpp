#include "components/robot_sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace nextview::robot_sim {
namespace {

/// Goals this close to the goal the robot stands at are that goal: the planner re-sends a
/// viewpoint's pose bit for bit, and moving there again would only add noise.
constexpr double kSameGoalTolerance = 1e-12;

Eigen::Quaterniond Rotation(const Eigen::Isometry3d& X) { return Eigen::Quaterniond(X.linear()).normalized(); }

bool Near(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b, double tolerance_m,
          double tolerance_rad) {
  return (X_world_a.translation() - X_world_b.translation()).norm() <= tolerance_m &&
         RotationAngle(X_world_a, X_world_b) <= tolerance_rad;
}

std::string Text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

double RotationAngle(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b) {
  const Eigen::Quaterniond q = Rotation(X_world_a).conjugate() * Rotation(X_world_b);
  // atan2 of the vector part keeps full precision near 0, where acos(w) loses half the digits.
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double MoveDuration(const Eigen::Isometry3d& X_world_from, const Eigen::Isometry3d& X_world_to,
                    const MotionLimits& limits) {
  if (!(limits.linear_speed_m_s > 0.0) || !(limits.angular_speed_rad_s > 0.0)) std::abort();
  const double distance_m = (X_world_to.translation() - X_world_from.translation()).norm();
  return std::max(distance_m / limits.linear_speed_m_s,
                  RotationAngle(X_world_from, X_world_to) / limits.angular_speed_rad_s);
}

Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& X_world_from, const Eigen::Isometry3d& X_world_to,
                                  double s) {
  if (!(s > 0.0)) return X_world_from;
  if (s >= 1.0) return X_world_to;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1.0 - s) * X_world_from.translation() + s * X_world_to.translation();
  X.linear() = Rotation(X_world_from).slerp(s, Rotation(X_world_to)).toRotationMatrix();
  return X;
}

std::optional<GoalProblem> CheckGoal(const std::string& frame_id, const std::string& expected_frame,
                                     const Eigen::Vector3d& position, const Eigen::Vector4d& q, double tolerance) {
  if (frame_id != expected_frame)
    return GoalProblem{"wrong_frame", "header.frame_id is '" + frame_id + "', not '" + expected_frame + "'"};
  static const char* const kAxes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(position(i)))
      return GoalProblem{"non_finite", std::string("pose.position.") + kAxes[i] + " is " + Text(position(i))};
  static const char* const kParts[] = {"w", "x", "y", "z"};
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(q(i)))
      return GoalProblem{"non_finite", std::string("pose.orientation.") + kParts[i] + " is " + Text(q(i))};
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > tolerance)
    return GoalProblem{"non_unit_quaternion", "pose.orientation is not a unit quaternion (norm " + Text(norm) + ")"};
  return std::nullopt;
}

RobotMotion::RobotMotion(RobotMotionConfig config, const Eigen::Isometry3d& X_world_camera_start)
    : config_(std::move(config)),
      noise_(config_.noise_seed, config_.noise_xy_sigma_m, config_.noise_yaw_sigma_rad),
      X_world_camera_(X_world_camera_start),
      X_world_camera_reached_goal_(X_world_camera_start) {
  if (!(config_.limits.linear_speed_m_s > 0.0) || !(config_.limits.angular_speed_rad_s > 0.0)) std::abort();
}

bool RobotMotion::Listed(const std::vector<Eigen::Isometry3d>& poses,
                         const Eigen::Isometry3d& X_world_camera_goal) const {
  return std::any_of(poses.begin(), poses.end(), [&](const Eigen::Isometry3d& X_world_camera_listed) {
    return Near(X_world_camera_listed, X_world_camera_goal, config_.match_tolerance_m, config_.match_tolerance_rad);
  });
}

CommandOutcome RobotMotion::Command(std::uint64_t goal_id, const Eigen::Isometry3d& X_world_camera_goal, double now_s) {
  CommandOutcome outcome;
  if (auto arrived = Advance(now_s)) outcome.answers.push_back(std::move(*arrived));
  if (Listed(config_.refused_goals, X_world_camera_goal)) {
    outcome.answers.push_back({goal_id, GoalResult::kRefused, "refused: the robot cannot reach this pose"});
    return outcome;
  }
  if (X_world_camera_reached_goal_ &&
      Near(*X_world_camera_reached_goal_, X_world_camera_goal, kSameGoalTolerance, kSameGoalTolerance)) {
    outcome.answers.push_back({goal_id, GoalResult::kAlreadyThere, ""});
    return outcome;
  }
  if (move_) outcome.answers.push_back({move_->goal_id, GoalResult::kPreempted, "preempted"});
  Move move;
  move.goal_id = goal_id;
  move.X_world_camera_from = X_world_camera_;
  move.X_world_camera_goal = X_world_camera_goal;
  // The error is drawn when the move starts and the path ends there, so the camera never jumps;
  // the duration is that of the path travelled, so neither speed limit is exceeded.
  move.X_world_camera_end = noise_.Apply(X_world_camera_goal);
  move.start_s = now_s;
  move.duration_s = MoveDuration(move.X_world_camera_from, move.X_world_camera_end, config_.limits);
  move.stalls = Listed(config_.stalled_goals, X_world_camera_goal);
  move_ = move;
  X_world_camera_reached_goal_.reset();
  outcome.started = std::move(move);
  return outcome;
}

void RobotMotion::Reset(const Eigen::Isometry3d& X_world_camera_start) {
  move_.reset();
  X_world_camera_ = X_world_camera_start;
  X_world_camera_reached_goal_ = X_world_camera_start;
}

std::optional<GoalAnswer> RobotMotion::Advance(double now_s) {
  if (!move_) return std::nullopt;
  const Move& move = *move_;
  // Arrival is decided on the end time itself: the fraction can round to just under 1 there.
  const bool ended = now_s >= move.start_s + move.duration_s;
  double s = ended ? 1.0 : (now_s - move.start_s) / move.duration_s;
  if (move.stalls) s = std::min(s, 0.5);
  if (s < 1.0) {
    X_world_camera_ = InterpolatePose(move.X_world_camera_from, move.X_world_camera_end, s);
    return std::nullopt;
  }
  X_world_camera_ = move.X_world_camera_end;
  X_world_camera_reached_goal_ = move.X_world_camera_goal;
  GoalAnswer answer{move.goal_id, GoalResult::kArrived, ""};
  move_.reset();
  return answer;
}

}  // namespace nextview::robot_sim
