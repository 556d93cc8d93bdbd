#include "components/scene_model/node.hpp"

#include <cstring>

#include "common/convert/msg_convert.hpp"
#include "components/scene_model/marker_msgs.hpp"
#include "components/scene_model/voxel_markers.hpp"

namespace nextview::scene_model {
namespace {

using estimation::InvalidInput;

/// The section's options, with the world's workspace box.
ServerConfig LoadConfig(const YAML::Node& root, const std::string& name, const world::WorldConfig& world) {
  ServerConfig config;
  try {
    config = config::Load<ServerConfig>(root, name);
  } catch (const config::ConfigError& e) {
    // Load names fields inside the section; Validate's cross-field errors lack the prefix.
    if (e.field().rfind(name + ".", 0) == 0) throw;
    throw config::ConfigError(name + "." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
  config.workspace_min_world_m = world.WorkspaceMin();
  config.workspace_max_world_m = world.WorkspaceMax();
  return config;
}

}  // namespace

SceneModelNode::SceneModelNode(const std::string& name, component::Context& context)
    : Component(name, context),
      world_(world::LoadWorld(context.config_root)),
      server_(LoadConfig(context.config_root, name, world_)),
      measurements_(participant(), "recognizer/measurement", dds::Qos::Default().KeepLast(10)),
      clouds_(participant(), "recognizer/points", dds::Qos::Default().KeepLast(2)),
      camera_pose_(participant(), "camera/pose", dds::Qos::Latched().KeepLast(16)),
      objects_(participant(), "scene_model/objects", dds::Qos::Latched()),
      octomap_(participant(), "scene_model/octomap", dds::Qos::Latched()),
      measurement_count_(status().Counter("measurements")),
      update_count_(status().Counter("updates")),
      cloud_count_(status().Counter("clouds")),
      detections_fused_(status().Counter("detections_fused")),
      instances_removed_(status().Counter("instances_removed")),
      transitions_(status().Counter("transitions")),
      registrations_(status().Counter("registrations")),
      camera_poses_(status().Counter("camera_poses")),
      clouds_without_their_pose_(status().Counter("clouds_without_their_pose")) {
  using visualization_msgs::msg::MarkerArray;
  if (server_.config().publish_markers) {
    markers_ = std::make_unique<dds::Writer<MarkerArray>>(participant(), "scene_model/markers",
                                                          dds::Qos::Default().KeepLast(1));
    geometry_ = CatalogueGeometry();
  }
  // As tf2_ros's broadcaster: reliable, keep last 100.
  if (server_.config().publish_tf)
    tf_ =
        std::make_unique<dds::Writer<tf2_msgs::msg::TFMessage>>(participant(), "tf", dds::Qos::Default().KeepLast(100));
  if (server_.config().publish_octomap_markers) {
    // Latched as the map: a viewer that joins late sees the map as it is.
    octomap_markers_ =
        std::make_unique<dds::Writer<MarkerArray>>(participant(), "scene_model/octomap_markers", dds::Qos::Latched());
    loop().Every(std::chrono::milliseconds(100), [this] { PublishOctomapMarkers(false); });
  }
  if (server_.RestoreSnapshot())
    log().info("scene_model: restored {} objects (model {}, measurement {}) from {}", server_.scene().objects.size(),
               server_.state().model_sequence, server_.state().measurement_sequence, server_.config().snapshot_file);
  status().Gauge("instances", [this] { return instances_.load(); });
  WatchDecoding(measurements_, "recognizer/measurement");
  WatchDecoding(clouds_, "recognizer/points");
  WatchDecoding(camera_pose_, "camera/pose");
  loop().OnData(measurements_, [this] { OnMeasurements(); });
  loop().OnData(clouds_, [this] { OnClouds(); });
  loop().OnData(camera_pose_, [this] { OnCameraPose(); });
  OnReset([this] {
    server_.Reset();
    X_world_camera_latest_.reset();
    camera_pose_by_stamp_.clear();
    instances_ = 0;
    Snapshot(false);
    Snapshot(true);
    PublishModel();
    PublishMap();
  });
}

SceneModelNode::~SceneModelNode() = default;

void SceneModelNode::Run() {
  // Latched: a planner that joins now gets the restored (or empty) model and map at once.
  PublishModel();
  PublishMap();
  loop().Run();
}

void SceneModelNode::OnCameraPose() {
  camera_pose_.TakeAll([this](const geometry_msgs::msg::PoseStamped& msg, const auto&) {
    try {
      X_world_camera_latest_ = convert::FromPoseMsg(msg.pose(), "camera/pose.pose");
      camera_pose_by_stamp_[convert::ToNanoseconds(msg.header().stamp())] = *X_world_camera_latest_;
      while (camera_pose_by_stamp_.size() > 64) camera_pose_by_stamp_.erase(camera_pose_by_stamp_.begin());
      camera_poses_.fetch_add(1);
    } catch (const InvalidInput& e) {
      status().Reject(std::string(estimation::InvalidInputKindName(e.kind())), e.what());
    }
  });
}

void SceneModelNode::OnMeasurements() {
  measurements_.TakeAll([this](const nextview_msgs::msg::Measurement& msg, const auto&) { HandleMeasurement(msg); });
}

void SceneModelNode::HandleMeasurement(const nextview_msgs::msg::Measurement& msg) {
  measurement_count_.fetch_add(1);
  const std::string where = "measurement " + std::to_string(msg.sequence_number());
  const auto& state = server_.state();
  if (state.model_sequence > 0 && msg.sequence_number() <= state.measurement_sequence) {
    status().Reject("old_sequence", where + ": sequence_number is not above the last fused one (" +
                                        std::to_string(state.measurement_sequence) + ")");
    return;
  }
  Observation observation;
  observation.sequence = msg.sequence_number();
  observation.viewpoint_id = msg.viewpoint_id();
  try {
    observation.X_world_camera = convert::FromPoseMsg(msg.camera_pose(), "camera_pose");
  } catch (const InvalidInput& e) {
    status().Reject(std::string(estimation::InvalidInputKindName(e.kind())), where + ": " + e.what());
    return;
  }
  for (std::size_t i = 0; i < msg.detections().size(); ++i) {
    try {
      observation.detections.push_back(
          convert::FromDetectionMsg(msg.detections()[i], "detections[" + std::to_string(i) + "]"));
      observation.message_index.push_back(i);
    } catch (const InvalidInput& e) {
      status().Reject(std::string(estimation::InvalidInputKindName(e.kind())), where + ": " + e.what());
    }
  }
  const ApplyResult result = server_.Apply(observation);
  for (const auto& rejection : result.rejections) status().Reject(rejection.kind, rejection.message);
  if (!result.applied) return;
  update_count_.fetch_add(1);
  if (result.transition_applied) transitions_.fetch_add(1);
  if (result.registration.applied) {
    registrations_.fetch_add(1);
    log().debug("measurement {}: registered with {} pairs: shift ({:.4f}, {:.4f}, {:.4f}) m, yaw {:.4f} rad",
                msg.sequence_number(), result.registration.pairs, result.registration.shift_m.x(),
                result.registration.shift_m.y(), result.registration.shift_m.z(), result.registration.yaw_rad);
  }
  for (const auto id : result.instance_of_detection)
    if (id != 0) detections_fused_.fetch_add(1);
  instances_removed_.fetch_add(result.removed.size());
  instances_.store(server_.scene().objects.size());
  Snapshot(false);  // before publishing: what a subscriber saw survives a crash
  PublishModel();
}

void SceneModelNode::OnClouds() {
  clouds_.TakeAll([this](const sensor_msgs::msg::PointCloud2& msg, const auto&) { HandleCloud(msg); });
}

void SceneModelNode::HandleCloud(const sensor_msgs::msg::PointCloud2& msg) {
  if (msg.header().frame_id() != world_.frame) {
    status().Reject("invalid_argument", "recognizer/points: header.frame_id '" + msg.header().frame_id() + "' is not " +
                                            world_.frame + " (clouds must be in the world frame)");
    return;
  }
  CloudLayout layout;
  layout.width = msg.width();
  layout.height = msg.height();
  layout.point_step = msg.point_step();
  layout.row_step = msg.row_step();
  layout.is_bigendian = msg.is_bigendian();
  for (const auto& f : msg.fields()) layout.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
  std::vector<Eigen::Vector3f> points;
  try {
    points = ExtractXyz(layout, msg.data());
  } catch (const InvalidInput& e) {
    status().Reject(std::string(estimation::InvalidInputKindName(e.kind())),
                    std::string("recognizer/points: ") + e.what());
    return;
  }
  std::optional<Eigen::Isometry3d> X_world_sensor;
  if (const auto it = camera_pose_by_stamp_.find(convert::ToNanoseconds(msg.header().stamp()));
      it != camera_pose_by_stamp_.end()) {
    X_world_sensor = it->second;
  } else {
    // No pose of the cloud's own stamp (a sensor that does not publish camera/pose, or one
    // older than the history): the newest one known, counted.
    X_world_sensor = X_world_camera_latest_ ? X_world_camera_latest_ : server_.state().X_world_last_camera;
    if (X_world_sensor) clouds_without_their_pose_.fetch_add(1);
  }
  if (!X_world_sensor) {
    status().Reject("no_camera_pose",
                    "recognizer/points: no camera pose yet (camera/pose or a measurement), "
                    "cloud dropped: its rays need a sensor origin");
    return;
  }
  server_.InsertCloud(points, X_world_sensor->translation());
  if (convert::ToNanoseconds(msg.header().stamp()) > convert::ToNanoseconds(map_stamp_))
    map_stamp_ = msg.header().stamp();
  cloud_count_.fetch_add(1);
  Snapshot(true);
  PublishMap();
}

void SceneModelNode::Snapshot(bool with_map) {
  try {
    if (with_map)
      server_.SaveMapSnapshot();
    else
      server_.SaveSnapshot();
  } catch (const std::exception& e) {
    status().Reject("snapshot_failed", e.what());
  }
}

void SceneModelNode::PublishModel() {
  nextview_msgs::msg::SceneModel msg;
  convert::ToSceneModelMsg(server_.scene(), server_.config().estimation, msg);
  msg.header().frame_id(world_.frame);
  msg.header().stamp(convert::NowMsg());
  msg.sequence_number(server_.state().model_sequence);
  msg.measurement_sequence(server_.state().measurement_sequence);
  objects_.Write(msg);
  if (markers_) markers_->Write(MakeMarkerArray(server_.scene(), geometry_, world_.frame, msg.header().stamp()));
  if (tf_) {
    const auto transforms = MakeObjectTf(server_.scene(), world_.frame, msg.header().stamp());
    if (!transforms.transforms().empty()) tf_->Write(transforms);
  }
}

void SceneModelNode::PublishMap() {
  // Stamped zero until a cloud is in (a restored map's time is unknown).
  auto msg = MakeOctomapMsg(server_.map(), map_stamp_);
  msg.header().frame_id(world_.frame);
  octomap_.Write(msg);
  PublishOctomapMarkers(true);
}

void SceneModelNode::PublishOctomapMarkers(bool map_changed) {
  if (!octomap_markers_) return;
  octomap_markers_due_ = octomap_markers_due_ || map_changed;
  if (!octomap_markers_due_) return;
  // Built only while someone reads them (a viewer, a recorder): 10-35 ms of this thread a map,
  // which the filter's own work should not wait for when nobody looks. The 100 ms check sends
  // the latest map soon after a reader appears.
  if (octomap_markers_->Matched() == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(server_.config().octomap_markers_period_s);
  if (octomap_markers_sent_ && now - *octomap_markers_sent_ < period) return;
  octomap_markers_due_ = false;
  octomap_markers_sent_ = now;
  const auto& config = server_.config();
  const VoxelMarkers voxels =
      MakeVoxelMarkers(server_.map(), MapBounds{config.workspace_min_world_m, config.workspace_max_world_m},
                       config.octomap_markers_resolution_m);
  octomap_markers_->Write(MakeOctomapMarkerArray(voxels, world_.frame, convert::NowMsg()));
  log().debug("scene_model/octomap_markers: {} occupied, {} unknown cubes of {} m in {:.1f} ms",
              voxels.occupied_centres_world_m.size(), voxels.unknown_centres_world_m.size(), voxels.voxel_m,
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - now).count());
}

octomap_msgs::msg::Octomap SceneModelNode::MakeOctomapMsg(const OccupancyMap& map,
                                                          const builtin_interfaces::msg::Time& stamp) {
  octomap_msgs::msg::Octomap msg;
  msg.header().frame_id("world");
  msg.header().stamp(stamp);
  msg.binary(true);
  msg.id("OcTree");
  msg.resolution(map.resolution_m());
  const std::string bytes = map.BinaryData();
  msg.data().resize(bytes.size());
  std::memcpy(msg.data().data(), bytes.data(), bytes.size());
  return msg;
}

}  // namespace nextview::scene_model
