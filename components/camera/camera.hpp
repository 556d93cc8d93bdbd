#pragma once
/// @file
/// `nextview run camera`: the stereo camera node. Takes stereo captures from
/// a CameraSource (sim, files, v4l2; see source.hpp) and publishes them with their calibration
/// and the camera pose, on command (`camera/goto`) and as a stream at rate_hz.
/// With motion internal the simulated camera moves itself to each command (at once, with the
/// paper's motion noise) and answers `nextview/move_result`; with motion external a robot
/// moves it (`nextview/goal_pose` from the planner), the pose is measured (`/tf` or a pose
/// topic), and a command is captured once the camera has arrived and is still, or the robot
/// reports the move done. Its frames go on /tf_static (left -> right optical) and, with motion
/// internal, /tf (world -> left optical with every pose; frames.hpp).
/// Topics and the choices behind them: components/camera/README.md.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/component/camera_pose_input.hpp"
#include "common/component/component.hpp"
#include "common/world/world.hpp"
#include "components/camera/arrival.hpp"
#include "components/camera/source.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nextview_msgs/msg/GroundTruth.h"
#include "nextview_msgs/msg/MoveResult.h"
#include "nextview_msgs/msg/ViewpointCommand.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::camera {

/// ViewpointCommand::viewpoint_id meaning "go to the command's `target` pose".
inline constexpr std::uint32_t kCustomViewpoint = 0;

class Camera final : public component::Component {
 public:
  struct Config {
    /// sim | files | v4l2.
    std::string source{"sim"};
    /// Capture stream rate from where the camera stands; 0: capture only on command (the loop).
    double rate_hz{5.0};
    /// internal: the sim camera moves itself to each command; external: a robot moves it.
    std::string motion{"internal"};
    /// external: where the measured pose comes from (pose_* options).
    component::CameraPoseInputConfig pose{.source = "tf"};
    /// external: when the camera has arrived (arrival_* options).
    ArrivalConfig arrival;
    /// Capture once at start (from the start viewpoint), before any command.
    bool capture_at_start{true};

    // sim
    /// Object database cache folder; empty: $XDG_CACHE_HOME/nextview/db (else ~/.cache/nextview/db, else out/db).
    std::string database_dir;
    std::uint64_t database_seed{sim::kDefaultDatabaseSeed};
    /// Classes to build (catalogue names); empty: all 100.
    std::vector<std::string> database_classes;
    std::string scene{"kitchen-fig4"};
    std::uint64_t pixel_noise_seed{1};
    std::uint64_t motion_noise_seed{1};
    double motion_noise_xy_sigma_m{0.0168};
    double motion_noise_yaw_sigma_rad{0.019};
    bool publish_ground_truth{true};
    sim::StereoCameraConfig camera;  ///< camera_* options
    sim::RendererConfig renderer;    ///< renderer_* options

    // files
    std::string files_dir;
    std::string calibration_file;
    bool files_loop{true};

    // v4l2
    std::string v4l2_device{"/dev/video0"};
    std::string v4l2_layout{"mono"};

    template <class V>
    void Visit(V& v) {
      using config::Range;
      v("source", source, "where images come from: sim (rendered world), files (PNG pairs), v4l2 (a real camera)",
        config::OneOf{{"sim", "files", "v4l2"}});
      v("rate_hz", rate_hz, "stream captures at this rate from where the camera stands; 0: only on camera/goto",
        Range<double>{0.0, 120.0});
      v("motion", motion,
        "internal: the sim camera moves itself to each command (at once, with motion noise); external: a robot "
        "moves it (nextview/goal_pose), captures wait for its arrival (pose_*, arrival_*)",
        config::OneOf{{"internal", "external"}});
      config::Prefixed<V> pose_options{v, "pose_"};
      pose.Visit(pose_options);
      config::Prefixed<V> arrival_options{v, "arrival_"};
      arrival.Visit(arrival_options);
      v("capture_at_start", capture_at_start,
        "capture once at start; off: the pose and ground truth are published at start, images on the first command");
      v("database_dir", database_dir,
        "sim: object database cache folder (built there on first use); empty: $XDG_CACHE_HOME/nextview/db, "
        "else ~/.cache/nextview/db, else out/db");
      v("database_seed", database_seed, "sim: seed the object database is built from",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("database_classes", database_classes, "sim: catalogue class names to build (small test databases); empty: all");
      v("scene", scene, "sim: kitchen-fig4, random:<seed>:<n>, or a scene YAML file");
      v("pixel_noise_seed", pixel_noise_seed, "sim: seed of the rendered pixel noise (mixed with the capture number)",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("motion_noise_seed", motion_noise_seed, "sim: seed of the motion noise",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("motion_noise_xy_sigma_m", motion_noise_xy_sigma_m,
        "sim: motion noise, standard deviation in world x and y per move (m; paper V.C: 16.8 mm)",
        Range<double>{0.0, 1.0});
      v("motion_noise_yaw_sigma_rad", motion_noise_yaw_sigma_rad,
        "sim: motion noise, standard deviation about world z per move (rad; paper V.C: 0.019)",
        Range<double>{0.0, 3.2});
      v("publish_ground_truth", publish_ground_truth,
        "sim: publish sim/ground_truth (latched; at the start and with every capture)");
      config::Prefixed<V> cam{v, "camera_"};
      camera.Visit(cam);
      config::Prefixed<V> ren{v, "renderer_"};
      renderer.Visit(ren);
      v("files_dir", files_dir, "files: folder of <name>_left.png / <name>_right.png pairs (+ calibration.yaml)");
      v("calibration_file", calibration_file,
        "files, v4l2: calibration YAML (width, height, fx, fy, cx, cy, baseline_m); empty: files: "
        "<files_dir>/calibration.yaml, v4l2: the camera_* intrinsics");
      v("files_loop", files_loop, "files: start over after the last pair (else stop with an error)");
      v("v4l2_device", v4l2_device, "v4l2: device path or index, opened with OpenCV's V4L2 backend");
      v("v4l2_layout", v4l2_layout, "v4l2: mono (left topics only) or side_by_side (one frame = left | right)",
        config::OneOf{{"mono", "side_by_side"}});
    }
    /// @throws config::ConfigError naming the field.
    void Validate() const;
  };

  Camera(const std::string& name, component::Context& context);
  ~Camera() override;
  void Run() override;

  /// The viewpoints commands may name (the world's; kCustomViewpoint is a free target pose).
  const std::vector<world::Viewpoint>& viewpoints() const { return viewpoints_.viewpoints; }

 private:
  void OnCommands();
  /// motion internal: moves to the target (motion noise) and answers move_result.
  void MoveItself(const nextview_msgs::msg::ViewpointCommand& command, const Eigen::Isometry3d& X_world_target);
  /// motion external: a new measured pose; captures a pending command once it has arrived.
  void OnMeasuredPose();
  /// motion external: the robot's answer to the pending command's goal.
  void OnMoveResult();
  void CaptureAndPublish();
  /// Publishes the commanded pose (latched), stamped as the capture it belongs to or now, and
  /// the ground truth the first time.
  void PublishPose(const builtin_interfaces::msg::Time* capture_stamp = nullptr);
  void PublishGroundTruth(const builtin_interfaces::msg::Time& stamp);

  Config config_;
  std::unique_ptr<CameraSource> source_;
  world::WorldConfig world_;
  world::ViewpointSet viewpoints_;
  MotionNoise motion_noise_;
  Eigen::Isometry3d X_world_camera_commanded_{Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d X_world_camera_true_{Eigen::Isometry3d::Identity()};
  std::uint32_t viewpoint_id_{0};
  /// motion external: the command waiting for the robot's arrival.
  std::optional<nextview_msgs::msg::ViewpointCommand> pending_command_;
  ArrivalMonitor arrival_;
  /// motion external: capture_at_start waits for the first measured pose.
  bool capture_when_pose_known_{false};
  std::unique_ptr<component::CameraPoseInput> pose_input_;

  dds::Writer<sensor_msgs::msg::Image> left_image_;
  dds::Writer<sensor_msgs::msg::Image> right_image_;
  dds::Writer<sensor_msgs::msg::CameraInfo> left_info_;
  dds::Writer<sensor_msgs::msg::CameraInfo> right_info_;
  dds::Writer<geometry_msgs::msg::PoseStamped> pose_;
  std::unique_ptr<dds::Writer<nextview_msgs::msg::GroundTruth>> ground_truth_;
  /// motion internal: world -> left optical with every pose (frames.hpp).
  std::unique_ptr<dds::Writer<tf2_msgs::msg::TFMessage>> tf_;
  /// Stereo sources: left optical -> right optical, once at start.
  std::unique_ptr<dds::Writer<tf2_msgs::msg::TFMessage>> tf_static_;
  dds::Reader<nextview_msgs::msg::ViewpointCommand> goto_;
  std::unique_ptr<dds::Writer<nextview_msgs::msg::MoveResult>> move_result_writer_;
  std::unique_ptr<dds::Reader<nextview_msgs::msg::MoveResult>> move_result_reader_;
  std::atomic<std::uint64_t>& captures_;
  std::atomic<std::uint64_t>& commands_;
  std::atomic<std::uint64_t>& moves_failed_;
  // Reused between captures: image buffers keep their capacity.
  sensor_msgs::msg::Image image_msg_;
};

}  // namespace nextview::camera
