#pragma once
/// @file
/// `nextview run robot_sim`: a simulated robot that carries the camera. It takes goals on
/// `nextview/goal_pose` (the left optical frame's desired pose in the world frame), moves
/// there (motion.hpp), broadcasts where the flange is on `tf` and the hand-eye transform on
/// `tf_static`, and answers each goal on `nextview/move_result`. Topics and options:
/// components/robot_sim/README.md.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/component/component.hpp"
#include "common/world/world.hpp"
#include "components/robot_sim/motion.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nextview_msgs/msg/MoveResult.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::robot_sim {

/// A rigid transform as six options: translation (m), then roll about x, pitch about y and yaw
/// about z (rad), applied in that order about the fixed axes (R = Rz(yaw) Ry(pitch) Rx(roll),
/// as ROS's RPY).
struct PoseOptions {
  double x_m{0.0};
  double y_m{0.0};
  double z_m{0.0};
  double roll_rad{0.0};
  double pitch_rad{0.0};
  double yaw_rad{0.0};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("x_m", x_m, "translation x (m)", Range<double>{-10.0, 10.0});
    v("y_m", y_m, "translation y (m)", Range<double>{-10.0, 10.0});
    v("z_m", z_m, "translation z (m)", Range<double>{-10.0, 10.0});
    v("roll_rad", roll_rad, "rotation about x (rad), applied first", Range<double>{-6.2832, 6.2832});
    v("pitch_rad", pitch_rad, "rotation about y (rad), applied second", Range<double>{-6.2832, 6.2832});
    v("yaw_rad", yaw_rad, "rotation about z (rad), applied last", Range<double>{-6.2832, 6.2832});
  }
  [[nodiscard]] Eigen::Isometry3d Isometry() const;
};

class RobotSim final : public component::Component {
 public:
  struct Config {
    double linear_speed_m_s{0.25};
    double angular_speed_rad_s{0.8};
    double tf_rate_hz{50.0};
    std::uint64_t motion_noise_seed{1};
    double motion_noise_xy_sigma_m{0.0168};
    double motion_noise_yaw_sigma_rad{0.019};
    std::string flange_frame{"robot_flange"};
    std::string camera_frame{"camera_left_optical"};
    /// X_flange_camera: where the camera sits on the flange (hand_eye_* options).
    PoseOptions hand_eye{0.0, 0.0, 0.05, 0.0, 0.0, 0.0};
    /// Viewpoint ids (integers >= 1) whose goals are refused, and whose goals stall halfway.
    std::vector<std::string> refuse_viewpoints;
    std::vector<std::string> stall_viewpoints;

    template <class V>
    void Visit(V& v) {
      using config::Range;
      v("linear_speed_m_s", linear_speed_m_s, "camera speed along the straight path (m/s)", Range<double>{1e-3, 10.0});
      v("angular_speed_rad_s", angular_speed_rad_s, "camera turn rate (rad/s)", Range<double>{1e-3, 20.0});
      v("tf_rate_hz", tf_rate_hz, "rate of tf (world -> flange), moving or not", Range<double>{1.0, 1000.0});
      v("motion_noise_seed", motion_noise_seed, "seed of the transition noise",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("motion_noise_xy_sigma_m", motion_noise_xy_sigma_m,
        "transition noise, standard deviation in world x and y per move (m; paper V.C: 16.8 mm)",
        Range<double>{0.0, 1.0});
      v("motion_noise_yaw_sigma_rad", motion_noise_yaw_sigma_rad,
        "transition noise, standard deviation about world z through the camera per move (rad; paper V.C: 0.019)",
        Range<double>{0.0, 3.2});
      v("flange_frame", flange_frame, "tf frame of the robot's flange (world -> flange on tf)");
      v("camera_frame", camera_frame, "tf frame of the left optical frame (flange -> camera on tf_static)");
      config::Prefixed<V> he{v, "hand_eye_"};
      hand_eye.Visit(he);
      v("refuse_viewpoints", refuse_viewpoints, "viewpoint ids whose goals are answered with a failure");
      v("stall_viewpoints", stall_viewpoints, "viewpoint ids whose goals stop halfway and are never answered");
    }
    /// @throws config::ConfigError naming the field (unknown viewpoint ids, empty or equal frames).
    void Validate() const;
  };

  RobotSim(const std::string& name, component::Context& context);
  void Run() override;

 private:
  void OnGoals();
  void Tick();
  double NowS() const;
  void Answer(const GoalAnswer& answer);
  void PublishTf(const builtin_interfaces::msg::Time& stamp);
  void PublishStaticTf();
  void LogMove(const Move& move);

  /// Where the robot stands at its start and after a reset: world.start_viewpoint.
  [[nodiscard]] Eigen::Isometry3d StartPose() const;

  Config config_;
  world::WorldConfig world_;
  world::ViewpointSet viewpoints_;
  Eigen::Isometry3d X_flange_camera_;
  RobotMotion motion_;
  std::chrono::steady_clock::time_point started_{std::chrono::steady_clock::now()};
  std::uint64_t next_goal_id_{1};
  /// The header stamp of every goal not yet answered, by goal id.
  std::map<std::uint64_t, builtin_interfaces::msg::Time> goal_stamps_;

  dds::Reader<geometry_msgs::msg::PoseStamped> goals_;
  dds::Writer<nextview_msgs::msg::MoveResult> results_;
  dds::Writer<tf2_msgs::msg::TFMessage> tf_;
  dds::Writer<tf2_msgs::msg::TFMessage> tf_static_;
  std::atomic<std::uint64_t>& goals_received_;
  std::atomic<std::uint64_t>& moves_;
  std::atomic<std::uint64_t>& arrived_;
  std::atomic<std::uint64_t>& refused_;
  std::atomic<std::uint64_t>& preempted_;
  std::atomic<std::uint64_t>& stalled_;
};

}  // namespace nextview::robot_sim
