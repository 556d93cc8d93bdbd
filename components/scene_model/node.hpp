#pragma once
/// @file
/// `nextview run scene_model`: the scene-model server node. Subscribes
/// recognizer/measurement, recognizer/points and camera/pose; publishes scene_model/objects
/// (SceneModel, latched), scene_model/octomap (octomap_msgs/Octomap binary, latched),
/// scene_model/markers (MarkerArray), the objects' frames on /tf and the map's voxels on
/// scene_model/octomap_markers (MarkerArray, latched). The Bayes filter, the map and
/// persistence are the core's (server.hpp), the visualization's geometry too (markers.hpp,
/// voxel_markers.hpp; messages in marker_msgs.hpp); this class converts messages and counts
/// rejections on the status topic.

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/component/component.hpp"
#include "common/world/world.hpp"
#include "components/scene_model/markers.hpp"
#include "components/scene_model/server.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nextview_msgs/msg/Measurement.h"
#include "nextview_msgs/msg/SceneModel.h"
#include "octomap_msgs/msg/Octomap.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace nextview::scene_model {

class SceneModelNode final : public component::Component {
 public:
  using Config = ServerConfig;

  /// Restores the snapshot when config.snapshot_file names one that exists.
  /// @throws config::ConfigError for bad config, std::runtime_error for a corrupt snapshot.
  SceneModelNode(const std::string& name, component::Context& context);
  ~SceneModelNode() override;
  /// Publishes the (restored or empty) model and map once, then runs the loop.
  void Run() override;

  /// The core, for in-process tests. Not thread-safe against a running loop.
  const SceneModelServer& server() const { return server_; }

  /// Builder, public for tests and tools (the markers' builders: marker_msgs.hpp).
  /// `stamp`: the time of the newest data in the map (its newest cloud's stamp).
  static octomap_msgs::msg::Octomap MakeOctomapMsg(const OccupancyMap& map, const builtin_interfaces::msg::Time& stamp);

 private:
  void OnMeasurements();
  void OnClouds();
  void OnCameraPose();
  void HandleMeasurement(const nextview_msgs::msg::Measurement& msg);
  void HandleCloud(const sensor_msgs::msg::PointCloud2& msg);
  void PublishModel();
  void PublishMap();
  /// scene_model/octomap_markers when due: after a map update (`map_changed`), at most once per
  /// octomap_markers_period_s (a later call, from the loop's timer, sends what waited).
  void PublishOctomapMarkers(bool map_changed);
  void Snapshot(bool with_map);

  world::WorldConfig world_;
  SceneModelServer server_;
  std::optional<Eigen::Isometry3d> X_world_camera_latest_;
  /// Recent camera poses by header stamp (ns): a cloud's rays start at the pose of its own
  /// images, not at wherever the camera has moved since.
  std::map<std::int64_t, Eigen::Isometry3d> camera_pose_by_stamp_;
  /// Stamp of the newest cloud in the map: the OctoMap's header stamp (the data's time, as
  /// ROS maps are stamped), which tells the planner which view the map already holds.
  builtin_interfaces::msg::Time map_stamp_;

  dds::Reader<nextview_msgs::msg::Measurement> measurements_;
  dds::Reader<sensor_msgs::msg::PointCloud2> clouds_;
  dds::Reader<geometry_msgs::msg::PoseStamped> camera_pose_;
  dds::Writer<nextview_msgs::msg::SceneModel> objects_;
  dds::Writer<octomap_msgs::msg::Octomap> octomap_;
  std::unique_ptr<dds::Writer<visualization_msgs::msg::MarkerArray>> markers_;
  std::unique_ptr<dds::Writer<tf2_msgs::msg::TFMessage>> tf_;
  std::unique_ptr<dds::Writer<visualization_msgs::msg::MarkerArray>> octomap_markers_;
  /// The class shapes the markers draw (the catalogue's).
  ClassGeometryLookup geometry_;
  /// A map update not yet on scene_model/octomap_markers, and when they last went out.
  bool octomap_markers_due_{false};
  std::optional<std::chrono::steady_clock::time_point> octomap_markers_sent_;

  std::atomic<std::uint64_t>& measurement_count_;
  std::atomic<std::uint64_t>& update_count_;
  std::atomic<std::uint64_t>& cloud_count_;
  std::atomic<std::uint64_t>& detections_fused_;
  std::atomic<std::uint64_t>& instances_removed_;
  std::atomic<std::uint64_t>& transitions_;
  std::atomic<std::uint64_t>& registrations_;
  std::atomic<std::uint64_t>& camera_poses_;
  std::atomic<std::uint64_t>& clouds_without_their_pose_;
  std::atomic<std::uint64_t> instances_{0};
};

}  // namespace nextview::scene_model
