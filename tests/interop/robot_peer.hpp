#pragma once
// The Cyclone DDS robot (tests/interop/cyclone/robot_peer.c) as a child process, and the
// camera poses it publishes on /tf as read by our Fast DDS runtime.
#include <Eigen/Geometry>

#include <chrono>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "geometry_msgs/msg/PoseStamped.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::test {

/// The command line that starts the robot with the camera at `X_world_camera`, for `timeout_s`.
inline std::vector<std::string> RobotPeerArgv(int domain, const Eigen::Isometry3d& X_world_camera, double timeout_s,
                                              bool move_result = false) {
  const Eigen::Vector3d p = X_world_camera.translation();
  const Eigen::Quaterniond q(X_world_camera.rotation());
  std::vector<std::string> argv{ROBOT_PEER};
  if (move_result) argv.push_back("--move-result");
  argv.push_back(std::to_string(domain));
  // Every digit: the robot starts exactly where the test computed.
  for (const double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), timeout_s}) {
    std::ostringstream text;
    text << std::setprecision(17) << v;
    argv.push_back(text.str());
  }
  return argv;
}

/// The goal a planner sends for the camera pose `X_world_camera`.
inline geometry_msgs::msg::PoseStamped GoalPose(const Eigen::Isometry3d& X_world_camera,
                                                std::chrono::system_clock::time_point stamp) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(stamp.time_since_epoch()).count();
  geometry_msgs::msg::PoseStamped goal;
  goal.header().frame_id("world");
  goal.header().stamp().sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  goal.header().stamp().nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
  const Eigen::Vector3d p = X_world_camera.translation();
  const Eigen::Quaterniond q(X_world_camera.rotation());
  goal.pose().position().x(p.x());
  goal.pose().position().y(p.y());
  goal.pose().position().z(p.z());
  goal.pose().orientation().x(q.x());
  goal.pose().orientation().y(q.y());
  goal.pose().orientation().z(q.z());
  goal.pose().orientation().w(q.w());
  return goal;
}

/// One world -> camera_left_optical transform off /tf.
struct CameraOnTf {
  double stamp_s{0};
  std::string frame_id, child_frame_id;
  Eigen::Vector3d p_world_camera{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q_world_camera{Eigen::Quaterniond::Identity()};
  /// The wall clock when this test took it.
  double received_s{0};
};

inline std::vector<CameraOnTf> CameraPoses(const tf2_msgs::msg::TFMessage& message) {
  const double now_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::vector<CameraOnTf> poses;
  for (const auto& t : message.transforms()) {
    CameraOnTf pose;
    pose.stamp_s = t.header().stamp().sec() + 1e-9 * t.header().stamp().nanosec();
    pose.frame_id = t.header().frame_id();
    pose.child_frame_id = t.child_frame_id();
    const auto& v = t.transform().translation();
    const auto& r = t.transform().rotation();
    pose.p_world_camera = {v.x(), v.y(), v.z()};
    pose.q_world_camera = Eigen::Quaterniond(r.w(), r.x(), r.y(), r.z());
    pose.received_s = now_s;
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace nextview::test
