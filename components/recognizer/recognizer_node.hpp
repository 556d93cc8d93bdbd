#pragma once
/// @file
/// `nextview run recognizer`: the DDS node around the recognizer core.
/// Subscribes the stereo images, their camera_info and the camera's pose (camera/pose, or the
/// robot's /tf: pose_* options); pairs left and right by header stamp with the pose at that
/// stamp (within pose_tolerance_s); publishes nextview_msgs/Measurement on
/// recognizer/measurement and the voxel-filtered stereo cloud on recognizer/points (world).
/// The viewpoint id is recovered from the pose: the configured viewpoint within the world's
/// tolerance (else 0, a custom target).
/// Bad input (size or encoding disagreeing with camera_info, empty image, missing
/// camera_info or pose, images that never pair) skips the frame, counted by reason.

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/component/camera_pose_input.hpp"
#include "common/component/component.hpp"
#include "common/sim/camera.hpp"
#include "common/world/world.hpp"
#include "components/recognizer/recognizer.hpp"
#include "components/recognizer/stereo_cloud.hpp"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nextview_msgs/msg/Measurement.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/PointCloud2.h"

namespace nextview::recognizer {

class RecognizerNode final : public component::Component {
 public:
  struct Config {
    std::string database_dir;
    std::uint64_t database_seed{sim::kDefaultDatabaseSeed};
    std::vector<std::string> database_classes;
    std::string model_file;
    bool publish_cloud{true};
    double pair_timeout_s{1.0};
    int max_pending_frames{8};
    /// Image and camera_info readers ask for reliable delivery (then only reliable writers
    /// match); off, they take best-effort writers too, as ROS 2 camera drivers publish.
    bool images_reliable{false};
    /// Where the camera's pose at each image's stamp comes from (pose_* options).
    component::CameraPoseInputConfig pose;
    RecognizerConfig recognizer;  ///< options without prefix
    StereoCloudConfig cloud;      ///< cloud_* options

    template <class V>
    void Visit(V& v) {
      using config::Range;
      v("database_dir", database_dir,
        "object database folder (built there on first use); empty: $XDG_CACHE_HOME/nextview/db, else "
        "~/.cache/nextview/db, else out/db");
      v("database_seed", database_seed, "seed the object database is built from",
        Range<std::uint64_t>{0, ~std::uint64_t{0}});
      v("database_classes", database_classes, "catalogue class names to build (small test databases); empty: all");
      v("model_file", model_file,
        "measurement model YAML (nextview calibrate); empty: components/recognizer/data/measurement_model.yaml");
      v("publish_cloud", publish_cloud, "publish the stereo point cloud on recognizer/points");
      v("pair_timeout_s", pair_timeout_s,
        "an image without its partner, camera_info or pose after this long is dropped (s)", Range<double>{0.01, 60.0});
      v("max_pending_frames", max_pending_frames, "frames waiting for their partner at most", Range<int>{1, 100});
      v("images_reliable", images_reliable,
        "images and camera_info read reliably (matches reliable writers only); off: best effort, which matches "
        "ROS 2 camera drivers' sensor-data writers too");
      config::Prefixed<V> pose_options{v, "pose_"};
      pose.Visit(pose_options);
      recognizer.Visit(v);
      config::Prefixed<V> cl{v, "cloud_"};
      cloud.Visit(cl);
    }
    /// @throws config::ConfigError naming the field.
    void Validate() const;
  };

  RecognizerNode(const std::string& name, component::Context& context);
  /// Builds the database and the recognizer's feature model and FLANN index into their caches
  /// for the `name` section of `root` unless they are there (minutes the first time), so that
  /// a tool can do it before it starts a loop with deadlines. @throws config::ConfigError.
  static void PrepareCaches(const YAML::Node& root, const std::string& name = "recognizer");
  ~RecognizerNode() override;

 private:
  struct Pending {
    std::optional<sensor_msgs::msg::Image> left, right;
    std::chrono::steady_clock::time_point first_seen;
  };
  using StampKey = std::pair<std::int32_t, std::uint32_t>;

  void OnImage(const sensor_msgs::msg::Image& image, bool right);
  void ProcessReady();
  /// Recognises one complete frame and publishes it, or rejects it (counted by reason).
  void Process(const Pending& frame, const Eigen::Isometry3d& X_world_camera);
  std::uint32_t ViewpointOf(const Eigen::Isometry3d& X_world_camera) const;

  Config config_;
  std::unique_ptr<sim::ObjectDatabase> db_;
  std::unique_ptr<Recognizer> recognizer_;
  world::WorldConfig world_;
  world::ViewpointSet viewpoints_;
  std::map<StampKey, Pending> pending_;
  std::optional<sensor_msgs::msg::CameraInfo> left_info_, right_info_;
  std::uint64_t sequence_{0};

  dds::Reader<sensor_msgs::msg::Image> left_image_reader_;
  dds::Reader<sensor_msgs::msg::Image> right_image_reader_;
  dds::Reader<sensor_msgs::msg::CameraInfo> left_info_reader_;
  dds::Reader<sensor_msgs::msg::CameraInfo> right_info_reader_;
  component::CameraPoseInput pose_input_;
  dds::Writer<nextview_msgs::msg::Measurement> measurement_writer_;
  dds::Writer<sensor_msgs::msg::PointCloud2> cloud_writer_;
  std::atomic<std::uint64_t>& frames_;
  std::atomic<std::uint64_t>& measurements_;
  std::atomic<std::uint64_t>& detections_;
};

}  // namespace nextview::recognizer
