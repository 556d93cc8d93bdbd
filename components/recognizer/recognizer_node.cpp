#include "components/recognizer/recognizer_node.hpp"

#include <cstring>

#include "common/convert/msg_convert.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::recognizer {
namespace {

using Clock = std::chrono::steady_clock;

/// Images and their camera_info: keep the newest two; best effort unless asked otherwise, so
/// that a camera driver's sensor-data writer (best effort, as ROS 2's) matches too.
dds::Qos ImageQos(const RecognizerNode::Config& config) {
  return (config.images_reliable ? dds::Qos::Default() : dds::Qos::SensorData()).KeepLast(2);
}

std::string StampText(const builtin_interfaces::msg::Time& t) {
  return std::to_string(t.sec()) + "." + std::to_string(t.nanosec());
}

/// Decodes an image message into grey (and RGB when it has colour). @return a problem, or "".
std::string DecodeImage(const sensor_msgs::msg::Image& msg, const sensor_msgs::msg::CameraInfo& info, const char* side,
                        sim::ImageU8& grey, sim::ImageU8* rgb) {
  const std::string where = std::string(side) + " image at " + StampText(msg.header().stamp());
  if (msg.width() == 0 || msg.height() == 0 || msg.data().empty()) return "empty:" + where + " is empty";
  if (msg.width() != info.width() || msg.height() != info.height())
    return "size_mismatch:" + where + " is " + std::to_string(msg.width()) + "x" + std::to_string(msg.height()) +
           ", its camera_info says " + std::to_string(info.width()) + "x" + std::to_string(info.height());
  int channels = 0;
  if (msg.encoding() == "rgb8" || msg.encoding() == "bgr8")
    channels = 3;
  else if (msg.encoding() == "mono8")
    channels = 1;
  else
    return "bad_encoding:" + where + " has encoding '" + msg.encoding() + "' (rgb8, bgr8 or mono8 expected)";
  const std::uint64_t row = static_cast<std::uint64_t>(msg.width()) * static_cast<std::uint64_t>(channels);
  if (msg.step() < row ||
      static_cast<std::uint64_t>(msg.data().size()) < static_cast<std::uint64_t>(msg.step()) * msg.height())
    return "size_mismatch:" + where + " has step " + std::to_string(msg.step()) + " and " +
           std::to_string(msg.data().size()) + " bytes, too few for " + std::to_string(msg.width()) + "x" +
           std::to_string(msg.height()) + " " + msg.encoding();
  const int w = static_cast<int>(msg.width()), h = static_cast<int>(msg.height());
  grey = sim::ImageU8(w, h, 1);
  if (rgb) *rgb = channels == 3 ? sim::ImageU8(w, h, 3) : sim::ImageU8();
  const bool bgr = msg.encoding() == "bgr8";
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = msg.data().data() + static_cast<std::size_t>(y) * msg.step();
    for (int x = 0; x < w; ++x) {
      if (channels == 1) {
        grey.at(x, y) = src[x];
        continue;
      }
      const std::uint8_t* p = src + 3 * x;
      const std::uint8_t r = bgr ? p[2] : p[0], g = p[1], b = bgr ? p[0] : p[2];
      grey.at(x, y) = sim::GreyOf(r, g, b);
      if (rgb) {
        rgb->at(x, y, 0) = r;
        rgb->at(x, y, 1) = g;
        rgb->at(x, y, 2) = b;
      }
    }
  }
  return "";
}

/// Calibration from the pair's camera_info (rectified: the right P has -fx * baseline).
std::string CalibrationOf(const sensor_msgs::msg::CameraInfo& left, const sensor_msgs::msg::CameraInfo& right,
                          StereoCalibration& out) {
  const auto& k = left.k();
  const auto& p = right.p();
  for (double v : k)
    if (!std::isfinite(v)) return "bad_camera_info:left camera_info K is not finite";
  if (!(k[0] > 0) || !(k[4] > 0)) return "bad_camera_info:left camera_info K has no positive focal length";
  if (!(p[0] > 0) || !std::isfinite(p[3])) return "bad_camera_info:right camera_info P has no focal length";
  const double baseline = -p[3] / p[0];
  if (!(baseline > 0)) return "bad_camera_info:right camera_info P gives baseline " + std::to_string(baseline) + " m";
  if (left.width() != right.width() || left.height() != right.height())
    return "bad_camera_info:left and right camera_info sizes differ";
  out.intrinsics =
      sim::CameraIntrinsics{static_cast<int>(left.width()), static_cast<int>(left.height()), k[0], k[4], k[2], k[5]};
  out.baseline_m = baseline;
  return "";
}

std::unique_ptr<sim::ObjectDatabase> LoadDatabase(const RecognizerNode::Config& config) {
  const std::filesystem::path dir =
      config.database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(config.database_dir);
  sim::DatabaseOptions options;
  options.only_classes = config.database_classes;
  return std::make_unique<sim::ObjectDatabase>(sim::BuildDatabase(config.database_seed, dir, options));
}

std::unique_ptr<Recognizer> MakeRecognizer(const std::string& name, const RecognizerNode::Config& config,
                                           const sim::ObjectDatabase& db) {
  const std::filesystem::path model_path =
      config.model_file.empty() ? DefaultModelPath() : std::filesystem::path(config.model_file);
  perception::MeasurementModel model = perception::MeasurementModel::Default();
  if (std::filesystem::exists(model_path) || !config.model_file.empty()) {
    try {
      model = perception::MeasurementModel::Load(model_path);
    } catch (const perception::ModelError& e) {
      throw config::ConfigError(name + ".model_file", e.what());
    }
  }
  return std::make_unique<Recognizer>(db, model, config.recognizer);
}

}  // namespace

void RecognizerNode::Config::Validate() const {
  recognizer.Validate();
  if (cloud.min_range_m >= cloud.max_range_m)
    throw config::ConfigError("cloud_min_range_m", "must be below cloud_max_range_m");
}

void RecognizerNode::PrepareCaches(const YAML::Node& root, const std::string& name) {
  const auto config = config::Load<Config>(root, name);
  recognizer::PrepareCaches(*LoadDatabase(config), config.recognizer);
}

RecognizerNode::RecognizerNode(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::Load<Config>(context.config_root, name)),
      // The database and the recognizer (feature model and FLANN index: seconds to load,
      // minutes to build once) before any endpoint: whoever sees this node's readers may
      // send it images and expect it to keep up.
      db_(LoadDatabase(config_)),
      recognizer_(MakeRecognizer(name, config_, *db_)),
      world_(world::LoadWorld(context.config_root)),
      viewpoints_(world::LoadViewpoints(world_)),
      left_image_reader_(participant(), "camera/left/image_raw", ImageQos(config_)),
      right_image_reader_(participant(), "camera/right/image_raw", ImageQos(config_)),
      left_info_reader_(participant(), "camera/left/camera_info", ImageQos(config_)),
      right_info_reader_(participant(), "camera/right/camera_info", ImageQos(config_)),
      pose_input_(participant(), loop(), status(), component::InWorldFrame(config_.pose, world_.frame)),
      measurement_writer_(participant(), "recognizer/measurement", dds::Qos::Default().KeepLast(10)),
      cloud_writer_(participant(), "recognizer/points", dds::Qos::Default().KeepLast(2)),
      frames_(status().Counter("frames")),
      measurements_(status().Counter("measurements")),
      detections_(status().Counter("detections")) {
  for (auto* reader : {&left_image_reader_, &right_image_reader_}) {
    const bool right = reader == &right_image_reader_;
    loop().OnData(*reader, [this, reader, right] {
      reader->TakeAll([this, right](const sensor_msgs::msg::Image& image, const auto&) { OnImage(image, right); });
      ProcessReady();
    });
  }
  loop().OnData(left_info_reader_, [this] {
    left_info_reader_.TakeAll([this](const sensor_msgs::msg::CameraInfo& info, const auto&) { left_info_ = info; });
    ProcessReady();
  });
  loop().OnData(right_info_reader_, [this] {
    right_info_reader_.TakeAll([this](const sensor_msgs::msg::CameraInfo& info, const auto&) { right_info_ = info; });
    ProcessReady();
  });
  pose_input_.OnUpdate([this] { ProcessReady(); });
  loop().Every(std::chrono::milliseconds(100), [this] { ProcessReady(); });
  WatchDecoding(left_image_reader_, "camera/left/image_raw");
  WatchDecoding(right_image_reader_, "camera/right/image_raw");
  WatchDecoding(left_info_reader_, "camera/left/camera_info");
  WatchDecoding(right_info_reader_, "camera/right/camera_info");
  OnReset([this] {
    pending_.clear();
    pose_input_.Clear();
  });
  log().info("recognizer: {} classes, FLANN index {}", db_->classes().size(),
             recognizer_->index_was_cached() ? "from the cache" : "built");
}

RecognizerNode::~RecognizerNode() = default;

void RecognizerNode::OnImage(const sensor_msgs::msg::Image& image, bool right) {
  const StampKey key{image.header().stamp().sec(), image.header().stamp().nanosec()};
  auto [it, inserted] = pending_.try_emplace(key);
  if (inserted) it->second.first_seen = Clock::now();
  (right ? it->second.right : it->second.left) = image;
  while (static_cast<int>(pending_.size()) > config_.max_pending_frames) {
    const auto& oldest = pending_.begin();
    status().Reject("unpaired", std::string(oldest->second.left ? "left" : "right") + " image at " +
                                    std::to_string(oldest->first.first) + "." + std::to_string(oldest->first.second) +
                                    " dropped: more than " + std::to_string(config_.max_pending_frames) +
                                    " frames wait for their partner");
    pending_.erase(oldest);
  }
}

void RecognizerNode::ProcessReady() {
  const auto now = Clock::now();
  const auto timeout = std::chrono::duration<double>(config_.pair_timeout_s);
  for (auto it = pending_.begin(); it != pending_.end();) {
    const auto& [key, frame] = *it;
    const std::string stamp = std::to_string(key.first) + "." + std::to_string(key.second);
    std::string no_pose;
    const auto X_world_camera =
        pose_input_.At(std::int64_t{key.first} * 1'000'000'000 + std::int64_t{key.second}, &no_pose);
    const bool complete = frame.left && frame.right && X_world_camera && left_info_ && right_info_;
    if (complete) {
      Process(frame, *X_world_camera);
      it = pending_.erase(it);
      continue;
    }
    if (now - frame.first_seen < timeout) {
      ++it;
      continue;
    }
    if (!frame.left || !frame.right)
      status().Reject("unpaired", std::string(frame.left ? "left" : "right") + " image at " + stamp + " has no " +
                                      (frame.left ? "right" : "left") + " image of the same stamp after " +
                                      std::to_string(config_.pair_timeout_s) + " s");
    else if (!left_info_ || !right_info_)
      status().Reject("missing_camera_info", std::string("no ") + (!left_info_ ? "left" : "right") +
                                                 " camera_info received; frame " + stamp + " skipped");
    else
      status().Reject("missing_pose", "no camera pose at stamp " + stamp + " (" + no_pose + "); frame skipped");
    it = pending_.erase(it);
  }
}

void RecognizerNode::Process(const Pending& frame, const Eigen::Isometry3d& X_world_camera) {
  frames_.fetch_add(1);
  auto reject = [this](const std::string& problem) {
    const auto colon = problem.find(':');
    status().Reject(problem.substr(0, colon), problem.substr(colon + 1));
  };
  StereoCalibration calibration;
  if (auto problem = CalibrationOf(*left_info_, *right_info_, calibration); !problem.empty()) return reject(problem);
  sim::ImageU8 left_grey, right_grey, left_rgb;
  if (auto problem = DecodeImage(*frame.left, *left_info_, "left", left_grey, &left_rgb); !problem.empty())
    return reject(problem);
  if (auto problem = DecodeImage(*frame.right, *right_info_, "right", right_grey, nullptr); !problem.empty())
    return reject(problem);
  std::vector<RecognizedObject> objects;
  try {
    objects = recognizer_->Recognize(left_grey, right_grey, left_rgb.empty() ? nullptr : &left_rgb, calibration,
                                     X_world_camera);
  } catch (const estimation::InvalidInput& e) {
    return reject(std::string("bad_image:") + e.what());
  }

  nextview_msgs::msg::Measurement measurement;
  measurement.header().stamp(frame.left->header().stamp());
  measurement.header().frame_id(world_.frame);
  measurement.sequence_number(++sequence_);
  measurement.viewpoint_id(ViewpointOf(X_world_camera));
  measurement.camera_pose(convert::ToPoseMsg(X_world_camera));
  for (const auto& o : objects)
    measurement.detections().push_back(convert::ToDetectionMsg(o.detection, o.matched_features, o.expected_features));
  measurement_writer_.Write(measurement);
  measurements_.fetch_add(1);
  detections_.fetch_add(objects.size());

  if (config_.publish_cloud) {
    const auto points = StereoCloud(left_grey, right_grey, calibration, X_world_camera, config_.cloud);
    sensor_msgs::msg::PointCloud2 cloud;
    cloud.header().stamp(frame.left->header().stamp());
    cloud.header().frame_id(world_.frame);
    cloud.height(1);
    cloud.width(static_cast<std::uint32_t>(points.size()));
    const char* names[3] = {"x", "y", "z"};
    for (std::uint32_t i = 0; i < 3; ++i) {
      sensor_msgs::msg::PointField field;
      field.name(names[i]);
      field.offset(4 * i);
      field.datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
      field.count(1);
      cloud.fields().push_back(field);
    }
    cloud.is_bigendian(false);
    cloud.point_step(12);
    cloud.row_step(static_cast<std::uint32_t>(12 * points.size()));
    cloud.data().resize(12 * points.size());
    for (std::size_t i = 0; i < points.size(); ++i) std::memcpy(cloud.data().data() + 12 * i, points[i].data(), 12);
    cloud.is_dense(true);
    cloud_writer_.Write(cloud);
  }
}

std::uint32_t RecognizerNode::ViewpointOf(const Eigen::Isometry3d& X_world_camera) const {
  // A simulated camera that moves itself publishes the viewpoint's own pose; a robot's
  // measured pose is off by its error: within the world's tolerance it stands at the viewpoint.
  const world::Viewpoint* viewpoint =
      viewpoints_.At(X_world_camera, world_.viewpoint_tolerance_m, world_.viewpoint_tolerance_rad);
  return viewpoint ? viewpoint->id : 0;
}

}  // namespace nextview::recognizer
