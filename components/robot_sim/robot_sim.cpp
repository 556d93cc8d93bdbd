#include "components/robot_sim/robot_sim.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/component/robot_contract.hpp"
#include "common/config/section.hpp"
#include "common/config/viewpoint_id.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/sim/camera.hpp"

namespace nextview::robot_sim {
namespace {

/// The pose of the viewpoint `text` names. @throws config::ConfigError naming `field`.
Eigen::Isometry3d ParseViewpoint(const world::ViewpointSet& viewpoints, const std::string& text,
                                 const std::string& field) {
  const world::Viewpoint* viewpoint = viewpoints.Find(config::ParseViewpointId(text, field));
  if (!viewpoint) throw config::ConfigError(field, "viewpoint " + text + " does not exist");
  return viewpoint->X_world_camera;
}

std::vector<Eigen::Isometry3d> ParseViewpoints(const world::ViewpointSet& viewpoints,
                                               const std::vector<std::string>& ids, const std::string& field) {
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t i = 0; i < ids.size(); ++i)
    poses.push_back(ParseViewpoint(viewpoints, ids[i], field + "[" + std::to_string(i) + "]"));
  return poses;
}

RobotMotionConfig MotionConfig(const RobotSim::Config& c, const world::ViewpointSet& viewpoints,
                               const std::string& section) {
  RobotMotionConfig motion;
  motion.limits = {c.linear_speed_m_s, c.angular_speed_rad_s};
  motion.noise_seed = c.motion_noise_seed;
  motion.noise_xy_sigma_m = c.motion_noise_xy_sigma_m;
  motion.noise_yaw_sigma_rad = c.motion_noise_yaw_sigma_rad;
  motion.refused_goals = ParseViewpoints(viewpoints, c.refuse_viewpoints, section + ".refuse_viewpoints");
  motion.stalled_goals = ParseViewpoints(viewpoints, c.stall_viewpoints, section + ".stall_viewpoints");
  return motion;
}

/// "(x, y, z) yaw" of a camera pose for the log: where it stands and which way it looks.
std::string Describe(const Eigen::Isometry3d& X_world_camera) {
  const Eigen::Vector3d p = X_world_camera.translation();
  const Eigen::Vector3d optical_axis = X_world_camera.linear().col(2);
  return fmt::format("({:.3f}, {:.3f}, {:.3f}) m, looking at azimuth {:.1f} deg", p.x(), p.y(), p.z(),
                     std::atan2(optical_axis.y(), optical_axis.x()) * 180.0 / 3.14159265358979323846);
}

}  // namespace

Eigen::Isometry3d PoseOptions::Isometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  X.linear() =
      (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return X;
}

void RobotSim::Config::Validate() const {
  for (const auto& [field, frame] :
       {std::pair{"flange_frame", &flange_frame}, std::pair{"camera_frame", &camera_frame}})
    if (frame->empty()) throw config::ConfigError(field, "must not be empty");
  if (flange_frame == camera_frame) throw config::ConfigError("camera_frame", "must differ from flange_frame");
}

RobotSim::RobotSim(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::LoadSection<Config>(context.config_root, name)),
      world_(world::LoadWorld(context.config_root)),
      viewpoints_(world::LoadViewpoints(world_)),
      X_flange_camera_(config_.hand_eye.Isometry()),
      motion_(MotionConfig(config_, viewpoints_, name), StartPose()),
      goals_(participant(), component::kGoalPoseTopic, dds::Qos::Default()),
      results_(participant(), component::kMoveResultTopic, dds::Qos::Default()),
      // tf2_ros's broadcasters: dynamic keep last 100; static latched (transient local, keep last 1).
      tf_(participant(), "tf", dds::Qos::Default().KeepLast(100)),
      tf_static_(participant(), "tf_static", dds::Qos::Latched()),
      goals_received_(status().Counter("goals")),
      moves_(status().Counter("moves")),
      arrived_(status().Counter("arrived")),
      refused_(status().Counter("refused")),
      preempted_(status().Counter("preempted")),
      stalled_(status().Counter("stalled")) {
  WatchDecoding(goals_, component::kGoalPoseTopic);
  loop().OnData(goals_, [this] { OnGoals(); });
  // A new episode starts where every episode starts, as the evaluation's runs do.
  OnReset([this] {
    motion_.Reset(StartPose());
    goal_stamps_.clear();
  });
  loop().Every(std::chrono::duration_cast<dds::WaitSetLoop::Clock::duration>(
                   std::chrono::duration<double>(1.0 / config_.tf_rate_hz)),
               [this] { Tick(); });
  log().info("robot_sim: standing at viewpoint {}: {}; {} m/s, {} rad/s", world_.start_viewpoint,
             Describe(motion_.X_world_camera()), config_.linear_speed_m_s, config_.angular_speed_rad_s);
}

Eigen::Isometry3d RobotSim::StartPose() const {
  return viewpoints_.Find(world_.start_viewpoint)->X_world_camera;  // LoadViewpoints checked it is there
}

void RobotSim::Run() {
  PublishStaticTf();
  builtin_interfaces::msg::Time stamp;
  component::StampNow(stamp);
  PublishTf(stamp);  // where the robot stands, before the first tick
  loop().Run();
}

double RobotSim::NowS() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

void RobotSim::OnGoals() {
  goals_.TakeAll([this](const geometry_msgs::msg::PoseStamped& goal, const auto&) {
    goals_received_.fetch_add(1);
    const auto& p = goal.pose().position();
    const auto& o = goal.pose().orientation();
    const Eigen::Vector3d position(p.x(), p.y(), p.z());
    const Eigen::Vector4d q(o.w(), o.x(), o.y(), o.z());
    const std::uint64_t goal_id = next_goal_id_++;
    goal_stamps_[goal_id] = goal.header().stamp();
    if (auto problem = CheckGoal(goal.header().frame_id(), world_.frame, position, q)) {
      status().Reject(problem->kind, std::string(component::kGoalPoseTopic) + ": " + problem->message);
      // Answered too, so a planner need not wait for its timeout to learn the goal was unusable.
      Answer({goal_id, GoalResult::kRejected, "rejected: " + problem->message});
      return;
    }
    const Eigen::Isometry3d X_world_camera_goal =
        Eigen::Translation3d(position) * Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
    const CommandOutcome outcome = motion_.Command(goal_id, X_world_camera_goal, NowS());
    for (const auto& answer : outcome.answers) Answer(answer);
    if (outcome.started) {
      moves_.fetch_add(1);
      if (outcome.started->stalls) stalled_.fetch_add(1);
      LogMove(*outcome.started);
    }
  });
}

void RobotSim::Tick() {
  builtin_interfaces::msg::Time stamp;
  component::StampNow(stamp);  // taken with the pose, so tf says when the camera was there
  const auto arrived = motion_.Advance(NowS());
  // The final pose goes out before the success, so whoever reads the result finds it on tf.
  PublishTf(stamp);
  if (arrived) Answer(*arrived);
}

void RobotSim::Answer(const GoalAnswer& answer) {
  switch (answer.result) {
    case GoalResult::kArrived:
      arrived_.fetch_add(1);
      break;
    case GoalResult::kRefused:
      refused_.fetch_add(1);
      break;
    case GoalResult::kPreempted:
      preempted_.fetch_add(1);
      break;
    case GoalResult::kAlreadyThere:
    case GoalResult::kRejected:  // counted by its kind in Reject()
      break;
  }
  nextview_msgs::msg::MoveResult result;
  component::StampNow(result.header().stamp());
  result.header().frame_id(world_.frame);
  result.goal_sequence(0);  // a goal_pose carries no sequence number; the stamp identifies it
  const auto stamp = goal_stamps_.find(answer.goal_id);
  if (stamp != goal_stamps_.end()) {
    result.goal_stamp(stamp->second);
    goal_stamps_.erase(stamp);
  }
  result.success(answer.success());
  result.message(answer.message);
  results_.Write(result);
  // Rejected goals were logged, rate-limited, by Reject().
  if (!answer.success() && answer.result != GoalResult::kRejected)
    log().info("robot_sim: goal failed: {}", answer.message);
}

void RobotSim::PublishTf(const builtin_interfaces::msg::Time& stamp) {
  const Eigen::Isometry3d X_world_flange = motion_.X_world_camera() * X_flange_camera_.inverse();
  tf2_msgs::msg::TFMessage message;
  message.transforms().push_back(
      convert::ToTransformStampedMsg(X_world_flange, world_.frame, config_.flange_frame, stamp));
  tf_.Write(message);
}

void RobotSim::PublishStaticTf() {
  builtin_interfaces::msg::Time stamp;
  component::StampNow(stamp);
  tf2_msgs::msg::TFMessage message;
  message.transforms().push_back(
      convert::ToTransformStampedMsg(X_flange_camera_, config_.flange_frame, config_.camera_frame, stamp));
  tf_static_.Write(message);
}

void RobotSim::LogMove(const Move& move) {
  log().info("robot_sim: move from {} to {}: {:.3f} m, {:.1f} deg, {:.2f} s{}", Describe(move.X_world_camera_from),
             Describe(move.X_world_camera_goal),
             (move.X_world_camera_end.translation() - move.X_world_camera_from.translation()).norm(),
             RotationAngle(move.X_world_camera_from, move.X_world_camera_end) * 180.0 / 3.14159265358979323846,
             move.duration_s, move.stalls ? " (configured to stall halfway)" : "");
}

}  // namespace nextview::robot_sim
