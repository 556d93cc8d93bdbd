#pragma once
/// @file
/// `nextview run planner`: the planner's DDS node. On every new scene model (a new
/// measurement_sequence on `scene_model/objects`) it plans from where the camera stands
/// (`camera/pose`, the measured pose), with the scene model's OctoMap (`scene_model/octomap`)
/// when there is one, publishes `planner/plan` (Table II), the candidates as frusta on
/// `planner/viewpoint_markers` and, unless it terminates, `camera/goto` and the same goal as
/// `nextview/goal_pose` for the robot. A move the robot
/// reports failed (`nextview/move_result`) or that does not arrive in time makes that
/// viewpoint unreachable for the episode, and the planner plans again without it.
/// Topics and choices: components/planner/README.md.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/component/camera_pose_input.hpp"
#include "common/component/component.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/world/world.hpp"
#include "components/planner/planner.hpp"
#include "components/planner/viewpoint_markers.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nextview_msgs/msg/MoveResult.h"
#include "nextview_msgs/msg/PlanResult.h"
#include "nextview_msgs/msg/SceneModel.h"
#include "nextview_msgs/msg/ViewpointCommand.h"
#include "octomap_msgs/msg/Octomap.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace nextview::planner {

/// An OctoMap (binary octomap_msgs/Octomap) as the planner's OccupancyMap.
/// @throws std::invalid_argument naming what is wrong with the message.
std::unique_ptr<OccupancyMap> OccupancyFromOctomapMsg(const octomap_msgs::msg::Octomap& msg);

/// planner/viewpoint_markers for `plan` (viewpoint_markers.hpp): a DELETEALL, then per
/// candidate a LINE_LIST `frustum` and a TEXT_VIEW_FACING `label` (ids = viewpoint ids), in
/// `frame_id`.
visualization_msgs::msg::MarkerArray MakeViewpointMarkers(const Plan& plan, std::span<const Candidate> candidates,
                                                          const sim::CameraIntrinsics& intrinsics,
                                                          const std::string& frame_id,
                                                          const builtin_interfaces::msg::Time& stamp);

class PlannerNode final : public component::Component {
 public:
  struct Config {
    PlannerConfig planner;
    /// Object database (its feature model predicts what a viewpoint sees).
    std::string database_dir;
    std::uint64_t database_seed{sim::kDefaultDatabaseSeed};
    std::vector<std::string> database_classes;
    /// The recognizer's measurement model (YAML, `nextview calibrate`); empty: the built-in default.
    std::string measurement_model_file;
    /// Use scene_model/octomap for occlusion (and exploration) when it is published.
    bool use_octomap{true};
    /// How long a plan waits for the OctoMap that holds the view just measured (its header
    /// stamp reaches the camera pose's); then it plans with the map it has, counted.
    double octomap_wait_s{2.0};
    /// A command that no new measurement follows within this long is sent again (its images
    /// were lost: a pair dropped, a link cut); 0: never.
    double command_repeat_s{10.0};
    /// A move that neither arrives (nextview/move_result success) nor brings a measurement
    /// within this long makes its viewpoint unreachable for the episode; 0: wait forever.
    double move_timeout_s{60.0};
    /// After each plan, the candidates as frusta coloured by reward on planner/viewpoint_markers.
    bool publish_viewpoint_markers{true};
    /// Where the camera stands: `topic` (camera/pose, the pose of each capture) or also the
    /// robot's `tf` (pose_* options), so that a plan made again after a failed move starts
    /// where the robot stopped.
    component::CameraPoseInputConfig pose;
    // The estimation settings a "what if" update needs (keep equal to the scene model's).
    double entropy_threshold{-12.0};
    double motion_sigma_xy_m{0.0168};
    double motion_sigma_yaw_rad{0.019};
    int max_components{5};

    template <class V>
    void Visit(V& v) {
      using config::Range;
      planner.Visit(v);
      v("database_dir", database_dir,
        "object database cache folder (built there on first use); empty: $XDG_CACHE_HOME/nextview/db, else "
        "~/.cache/nextview/db, else out/db");
      v("database_seed", database_seed, "seed the object database is built from",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("database_classes", database_classes, "catalogue class names to build (small test databases); empty: all");
      v("measurement_model_file", measurement_model_file,
        "the recognizer's measurement model (YAML); empty: the built-in default");
      v("use_octomap", use_octomap, "let occupied space in scene_model/octomap occlude (and unknown space explore)");
      v("octomap_wait_s", octomap_wait_s,
        "a plan waits this long for the OctoMap holding the view just measured, then uses the map it has (s)",
        Range<double>{0.0, 60.0});
      v("command_repeat_s", command_repeat_s,
        "a command that arrived and no new measurement follows within this long is sent again (s; 0: never)",
        Range<double>{0.0, 3600.0});
      v("move_timeout_s", move_timeout_s,
        "a move with no arrival (nextview/move_result) and no measurement within this long makes its viewpoint "
        "unreachable for the episode (s; 0: wait forever)",
        Range<double>{0.0, 86400.0});
      v("publish_viewpoint_markers", publish_viewpoint_markers,
        "after each plan, publish planner/viewpoint_markers: every candidate's frustum coloured by its reward, the "
        "chosen one highlighted");
      config::Prefixed<V> pose_options{v, "pose_"};
      pose.Visit(pose_options);
      v("entropy_threshold", entropy_threshold, "an object is satisfied under this Eq. 13 bound (nats; as scene_model)",
        Range<double>{-100.0, 100.0});
      v("motion_sigma_xy_m", motion_sigma_xy_m, "transition noise per move, world x and y (m; paper V.C)",
        Range<double>{0.0, 1.0});
      v("motion_sigma_yaw_rad", motion_sigma_yaw_rad, "transition noise per move about world z (rad; paper V.C)",
        Range<double>{0.0, 3.1416});
      v("max_components", max_components, "components a predicted posterior keeps (as scene_model)", Range<int>{1, 64});
    }
    /// @throws config::ConfigError naming the field.
    void Validate() const;
    [[nodiscard]] estimation::EstimationConfig Estimation() const;
  };

  PlannerNode(const std::string& name, component::Context& context);
  ~PlannerNode() override;

  /// The candidate viewpoints: the world's.
  [[nodiscard]] const std::vector<world::Viewpoint>& viewpoints() const { return viewpoints_.viewpoints; }

 private:
  void OnScene();
  void OnPose();
  void OnOctomap();
  void OnMoveResult();
  /// A new episode: the views taken, the unreachable viewpoints and the step count go.
  void Reset();
  /// The move to `viewpoint_id` failed: unreachable for the episode, and a new plan from the
  /// scene model the failed one came from.
  void GiveUpMove(const std::string& why);
  /// Gives up a move that has not arrived within move_timeout_s.
  void GiveUpLateMove();
  /// Plans for the pending scene once the map holds the camera's current view (or the wait
  /// is over).
  void PlanWhenMapIsReady();
  /// Sends the last command again when no measurement has followed it (command_repeat_s).
  void RepeatUnansweredCommand();
  void PlanFor(const nextview_msgs::msg::SceneModel& msg);
  // PlanFor's steps.
  /// The scene model's hypotheses; one that fails decoding is rejected, the others kept.
  estimation::Scene DecodeBelief(const nextview_msgs::msg::SceneModel& msg);
  /// A plan over `belief` from where the camera stands, with the map and the views taken.
  [[nodiscard]] PlanInput PlanInputFor(const estimation::Scene& belief) const;
  /// The plan's counters and rejections (skipped objects, failed candidates).
  void CountPlan(const Plan& plan);
  void PublishPlan(const nextview_msgs::msg::SceneModel& msg, const Plan& plan);
  /// camera/goto and nextview/goal_pose to `viewpoint_id`, remembered until a measurement
  /// answers it.
  void SendCommand(std::uint32_t viewpoint_id);
  void LogMove(const nextview_msgs::msg::SceneModel& msg, const Plan& plan);

  Config config_;
  sim::ObjectDatabase database_;
  world::WorldConfig world_;
  world::ViewpointSet viewpoints_;
  /// With pose_source tf: the robot's pose between captures (camera/pose comes with captures).
  std::unique_ptr<component::CameraPoseInput> robot_pose_;
  std::vector<Candidate> candidates_;
  std::unique_ptr<Planner> planner_;

  dds::Reader<nextview_msgs::msg::SceneModel> scene_;
  dds::Reader<geometry_msgs::msg::PoseStamped> pose_;
  std::unique_ptr<dds::Reader<octomap_msgs::msg::Octomap>> octomap_;
  dds::Writer<nextview_msgs::msg::PlanResult> plan_;
  dds::Writer<nextview_msgs::msg::ViewpointCommand> goto_;
  dds::Writer<geometry_msgs::msg::PoseStamped> goal_pose_;
  dds::Reader<nextview_msgs::msg::MoveResult> move_result_;
  std::unique_ptr<dds::Writer<visualization_msgs::msg::MarkerArray>> viewpoint_markers_;

  Eigen::Isometry3d X_world_camera_{Eigen::Isometry3d::Identity()};
  bool have_pose_{false};
  std::uint32_t commanded_viewpoint_{0};
  std::unique_ptr<OccupancyMap> occupancy_;
  bool have_octomap_{false};
  std::int64_t octomap_stamp_ns_{0};  ///< header stamp of the map: its newest cloud's
  std::int64_t pose_stamp_ns_{0};     ///< header stamp of camera/pose: the view last captured
  std::optional<nextview_msgs::msg::SceneModel> pending_scene_;
  std::chrono::steady_clock::time_point pending_since_;
  /// The last command until a measurement answers it: when it went out, and whether the
  /// robot has reported it arrived.
  std::optional<nextview_msgs::msg::ViewpointCommand> unanswered_command_;
  std::chrono::steady_clock::time_point command_sent_at_;
  bool command_arrived_{false};
  /// The scene model the last plan was made from: planned again when its move fails.
  std::optional<nextview_msgs::msg::SceneModel> planned_scene_;
  /// Viewpoints the robot failed to reach this episode, with why.
  std::map<std::uint32_t, std::string> unreachable_this_episode_;
  std::optional<std::uint64_t> last_measurement_sequence_;
  std::uint64_t command_sequence_{0};
  int steps_{0};
  /// The views taken, with the unknown space each saw through (exploration).
  std::vector<TakenView> views_taken_;

  std::atomic<std::uint64_t>& plans_;
  std::atomic<std::uint64_t>& commands_;
  std::atomic<std::uint64_t>& terminations_;
  std::atomic<std::uint64_t>& empty_scenes_;
  std::atomic<std::uint64_t>& unreachable_;
  std::atomic<std::uint64_t>& failed_;
  std::atomic<std::uint64_t>& plans_with_older_map_;
  std::atomic<std::uint64_t>& commands_repeated_;
  std::atomic<std::uint64_t>& moves_failed_;
  std::atomic<std::uint64_t>& moves_timed_out_;
  nextview_msgs::msg::SceneModel scene_msg_;  // reused between takes
};

}  // namespace nextview::planner
