#pragma once
/// @file
/// Where the camera was when an image was taken, for components that take images: either the
/// camera's own geometry_msgs/PoseStamped topic, or the robot's transform tree on /tf and
/// /tf_static (a transform buffer, interpolated to the image's stamp). The component owns it;
/// its readers run on the component's loop, which also calls the OnUpdate handlers, so nothing
/// here is locked: call every member from the loop thread (or before Run()).

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/component/status.hpp"
#include "common/config/config.hpp"
#include "common/dds/endpoint.hpp"
#include "common/dds/waitset_loop.hpp"
#include "common/transform/transform_buffer.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::component {

/// Where camera poses come from. The owner chooses the config section, or embeds these options
/// in its own config with a prefix and checks them in its Validate():
///
///     CameraPoseInputConfig pose;
///     template <class V> void Visit(V& v) { config::Prefixed<V> p{v, "pose_"}; pose.Visit(p); }
///
/// Validate() names this struct's fields ("camera_frame"); the owner adds its prefix.
struct CameraPoseInputConfig {
  std::string source{"topic"};
  std::string topic{"camera/pose"};
  std::string tf_topic{"tf"};
  std::string tf_static_topic{"tf_static"};
  /// Not an option: the world section's frame (world.frame), which the owner sets with
  /// InWorldFrame, so that no component can disagree with the others about it.
  std::string world_frame{"world"};
  std::string camera_frame{"camera_left_optical"};
  double tolerance_s{0.05};
  double cache_s{10.0};

  template <class V>
  void Visit(V& v) {
    v("source", source,
      "where camera poses come from: topic (geometry_msgs/PoseStamped on `topic`) or tf (the transform tree on "
      "`tf_topic` and `tf_static_topic`)",
      config::OneOf{{"topic", "tf"}});
    v("topic", topic, "PoseStamped topic of the camera's pose in the world frame (source topic)");
    v("tf_topic", tf_topic, "topic of dynamic transforms, tf2_msgs/TFMessage (source tf)");
    v("tf_static_topic", tf_static_topic, "topic of static transforms, latched (source tf)");
    v("camera_frame", camera_frame, "the camera's optical frame: z forward, x right, y down (source tf)");
    v("tolerance_s", tolerance_s,
      "an image stamp this far from the pose data still gets the nearest pose (tf: outside the transforms' time "
      "span; topic: from the nearest PoseStamped)",
      config::Range<double>{0.0, 10.0});
    v("cache_s", cache_s, "seconds of poses kept behind the newest", config::Range<double>{0.1, 3600.0});
  }
  /// @throws config::ConfigError for empty topic or frame names or world_frame == camera_frame.
  void Validate() const;
};

/// `config` with `world_frame`, the world section's frame.
inline CameraPoseInputConfig InWorldFrame(CameraPoseInputConfig config, const std::string& world_frame) {
  config.world_frame = world_frame;
  return config;
}

/// X_world_camera by image stamp, from camera/pose or /tf and /tf_static.
class CameraPoseInput {
 public:
  /// Creates the readers and attaches them to `loop`; rejected inputs are counted on
  /// `status`: "bad_pose" (a PoseStamped), "bad_transform" (one transform of a TFMessage,
  /// the others are kept), "rejected.undecodable.<topic>" (samples that failed to decode).
  /// Counters: "pose_input.updates" (batches of samples that brought pose data),
  /// "pose_input.ignored" (transforms of a stamp tf2 already holds; poses and transforms
  /// older than the newest by more than cache_s: when stamps jump back, Clear() first). A pose
  /// of a stamp already held replaces it.
  /// @pre `config` passed Validate(); participant, loop and status outlive this object.
  CameraPoseInput(dds::Participant& participant, dds::WaitSetLoop& loop, StatusReporter& status,
                  const CameraPoseInputConfig& config);
  ~CameraPoseInput();
  CameraPoseInput(const CameraPoseInput&) = delete;
  CameraPoseInput& operator=(const CameraPoseInput&) = delete;

  /// X_world_camera at stamp_ns. tf: interpolated along the chain world_frame <- camera_frame,
  /// the nearest data's within tolerance_s outside it. topic: the PoseStamped of exactly that
  /// stamp, else the nearest one within tolerance_s (poses are not interpolated: a camera
  /// publishes one per capture). @return nullopt with *why set when there is none.
  std::optional<Eigen::Isometry3d> At(std::int64_t stamp_ns, std::string* why) const;
  /// The newest pose and its stamp (tf: the chain's newest common time, 0 for a static-only
  /// chain); nullopt before there is any.
  std::optional<std::pair<Eigen::Isometry3d, std::int64_t>> Latest() const;
  /// Calls `on_update` on the loop thread after each batch of samples that brought pose data,
  /// so the owner can retry what waited for a pose. Handlers run in the order added.
  void OnUpdate(std::function<void()> on_update);
  /// Forgets the poses, for a new episode. tf: static transforms stay (/tf_static is latched
  /// and is not sent again).
  void Clear();

  const CameraPoseInputConfig& config() const { return config_; }

 private:
  void TakePoses();
  void TakeTransforms(dds::Reader<tf2_msgs::msg::TFMessage>& reader, const std::string& topic, bool is_static);
  void Notify();

  CameraPoseInputConfig config_;
  StatusReporter& status_;
  std::atomic<std::uint64_t>& updates_;
  std::atomic<std::uint64_t>& ignored_;
  std::vector<std::function<void()>> on_update_;
  // source topic
  std::unique_ptr<dds::Reader<geometry_msgs::msg::PoseStamped>> pose_reader_;
  std::map<std::int64_t, Eigen::Isometry3d> X_world_camera_by_stamp_ns_;
  // source tf
  std::unique_ptr<dds::Reader<tf2_msgs::msg::TFMessage>> tf_reader_;
  std::unique_ptr<dds::Reader<tf2_msgs::msg::TFMessage>> tf_static_reader_;
  std::unique_ptr<transform::TransformBuffer> buffer_;
};

}  // namespace nextview::component
