#include "components/scene_model/node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "common/convert/msg_convert.hpp"
#include "common/sim/database.hpp"
#include "components/scene_model/markers.hpp"

namespace nextview::scene_model {
namespace {

using estimation::InvalidInput;

const std::vector<std::string>& ClassNames() {
  static const std::vector<std::string> names = sim::CatalogueClassNames();
  return names;
}

std::string ClassName(estimation::ClassId id) {
  return id >= 1 && id <= ClassNames().size() ? ClassNames()[id - 1] : "class " + std::to_string(id);
}

/// A colour per instance (golden-angle hues), so one object's components read as one.
std_msgs::msg::ColorRGBA InstanceColour(estimation::InstanceId id, double alpha) {
  const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  std_msgs::msg::ColorRGBA c;
  c.r(static_cast<float>(0.2 + 0.8 * r));
  c.g(static_cast<float>(0.2 + 0.8 * g));
  c.b(static_cast<float>(0.2 + 0.8 * b));
  c.a(static_cast<float>(alpha));
  return c;
}

visualization_msgs::msg::Marker BaseMarker(const builtin_interfaces::msg::Time& stamp, const char* ns, std::int32_t id,
                                           std::int32_t type) {
  visualization_msgs::msg::Marker m;
  m.header().frame_id("world");
  m.header().stamp(stamp);
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(visualization_msgs::msg::Marker_Constants::ADD);
  m.pose().orientation().w(1.0);
  return m;
}

void SetEllipsoid(visualization_msgs::msg::Marker& m, const Ellipsoid& e) {
  m.pose().position().x(e.center.x());
  m.pose().position().y(e.center.y());
  m.pose().position().z(e.center.z());
  m.pose().orientation().w(e.orientation.w());
  m.pose().orientation().x(e.orientation.x());
  m.pose().orientation().y(e.orientation.y());
  m.pose().orientation().z(e.orientation.z());
  m.scale().x(e.diameters_m.x());
  m.scale().y(e.diameters_m.y());
  m.scale().z(e.diameters_m.z());
}

geometry_msgs::msg::Point ToPoint(const Eigen::Vector3d& p) {
  geometry_msgs::msg::Point point;
  point.x(p.x());
  point.y(p.y());
  point.z(p.z());
  return point;
}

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
  if (server_.config().publish_markers)
    markers_ = std::make_unique<dds::Writer<visualization_msgs::msg::MarkerArray>>(participant(), "scene_model/markers",
                                                                                   dds::Qos::Default().KeepLast(1));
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
  if (markers_) {
    auto markers = MakeMarkers(server_.scene());
    for (auto& marker : markers.markers()) marker.header().frame_id(world_.frame);
    markers_->Write(markers);
  }
}

void SceneModelNode::PublishMap() {
  // Stamped zero until a cloud is in (a restored map's time is unknown).
  auto msg = MakeOctomapMsg(server_.map(), map_stamp_);
  msg.header().frame_id(world_.frame);
  octomap_.Write(msg);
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

visualization_msgs::msg::MarkerArray SceneModelNode::MakeMarkers(const estimation::Scene& scene) {
  using visualization_msgs::msg::Marker_Constants::ARROW;
  using visualization_msgs::msg::Marker_Constants::SPHERE;
  using visualization_msgs::msg::Marker_Constants::TEXT_VIEW_FACING;
  const auto stamp = convert::NowMsg();
  visualization_msgs::msg::MarkerArray array;
  // DELETEALL first: markers of merged, pruned or removed components vanish.
  auto clear = BaseMarker(stamp, "", 0, SPHERE);
  clear.action(visualization_msgs::msg::Marker_Constants::DELETEALL);
  array.markers().push_back(clear);
  const SceneGlyphs glyphs = MakeGlyphs(scene);
  std::int32_t id = 0;
  for (const auto& g : glyphs.components) {
    ++id;
    // Transparency by weight, never fully invisible.
    const double alpha = 0.15 + 0.75 * std::clamp(g.weight, 0.0, 1.0);
    auto translation = BaseMarker(stamp, "translation_97", id, SPHERE);
    SetEllipsoid(translation, g.translation);
    translation.color(InstanceColour(g.instance_id, alpha));
    array.markers().push_back(translation);
    auto axis = BaseMarker(stamp, "rotation_axis", id, ARROW);
    axis.points().push_back(ToPoint(g.axis_start_m));
    axis.points().push_back(ToPoint(g.axis_end_m));
    axis.scale().x(0.003);  // shaft diameter
    axis.scale().y(0.006);  // head diameter
    axis.scale().z(0.01);   // head length
    axis.color(InstanceColour(g.instance_id, alpha));
    array.markers().push_back(axis);
    auto rotation = BaseMarker(stamp, "rotation_97", id, SPHERE);
    SetEllipsoid(rotation, g.rotation);
    rotation.color(InstanceColour(g.instance_id, 0.5 * alpha));
    array.markers().push_back(rotation);
  }
  for (const auto& label : glyphs.labels) {
    auto text = BaseMarker(stamp, "label", static_cast<std::int32_t>(label.instance_id), TEXT_VIEW_FACING);
    text.pose().position().x(label.position_m.x());
    text.pose().position().y(label.position_m.y());
    text.pose().position().z(label.position_m.z() + 0.08);
    text.scale().z(0.025);  // text height
    text.color(InstanceColour(label.instance_id, 1.0));
    char line[160];
    std::snprintf(line, sizeof line, "#%u %s %.2f", static_cast<unsigned>(label.instance_id),
                  ClassName(label.class_id).c_str(), label.probability);
    text.text(line);
    array.markers().push_back(text);
  }
  return array;
}

}  // namespace nextview::scene_model
