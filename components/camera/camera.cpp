#include "components/camera/camera.hpp"

#include <array>
#include <cmath>
#include <cstdlib>

#include "common/convert/msg_convert.hpp"
#include "components/camera/frames.hpp"

namespace nextview::camera {
namespace {

void Rethrow(const char* prefix, const config::ConfigError& e) {
  throw config::ConfigError(prefix + e.field(), std::string(e.what()).substr(e.field().size() + 2));
}

std::unique_ptr<CameraSource> MakeSource(const Camera::Config& c) {
  if (c.source == "files") return MakeFilesSource(c.files_dir, c.calibration_file, c.files_loop);
  if (c.source == "v4l2") {
    Calibration calibration{c.camera.width, c.camera.height, c.camera.fx,        c.camera.fy,
                            c.camera.cx,    c.camera.cy,     c.camera.baseline_m};
    if (!c.calibration_file.empty()) calibration = LoadCalibration(c.calibration_file);
    return MakeV4l2Source(c.v4l2_device, c.v4l2_layout == "side_by_side", calibration);
  }
  SimSourceOptions options;
  options.database_dir = c.database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(c.database_dir);
  options.database_seed = c.database_seed;
  options.database_classes = c.database_classes;
  options.scene = c.scene;
  options.camera = c.camera;
  options.renderer = c.renderer;
  options.noise_seed = c.pixel_noise_seed;
  return MakeSimSource(options);
}

sensor_msgs::msg::CameraInfo MakeCameraInfo(const Calibration& c, bool right) {
  sensor_msgs::msg::CameraInfo info;
  info.header().frame_id(right ? kRightOpticalFrame : kLeftOpticalFrame);
  info.width(static_cast<std::uint32_t>(c.width));
  info.height(static_cast<std::uint32_t>(c.height));
  info.distortion_model("plumb_bob");
  info.d(std::vector<double>(5, 0.0));
  info.k({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1});
  info.r({1, 0, 0, 0, 1, 0, 0, 0, 1});
  const Eigen::Matrix<double, 3, 4> P = ProjectionMatrix(c, right);  // right: P[3] = -fx * baseline_m
  std::array<double, 12> p{};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 4; ++col) p[static_cast<std::size_t>(4 * row + col)] = P(row, col);
  info.p(p);
  return info;
}

tf2_msgs::msg::TFMessage ToTfMessage(const FrameTransform& t, const builtin_interfaces::msg::Time& stamp) {
  tf2_msgs::msg::TFMessage message;
  message.transforms().push_back(convert::ToTransformStampedMsg(t.X_parent_child, t.parent, t.child, stamp));
  return message;
}

void FillImage(const sim::ImageU8& image, const char* frame_id, const builtin_interfaces::msg::Time& stamp,
               sensor_msgs::msg::Image& msg) {
  msg.header().frame_id(frame_id);
  msg.header().stamp(stamp);
  msg.width(static_cast<std::uint32_t>(image.width));
  msg.height(static_cast<std::uint32_t>(image.height));
  msg.encoding("rgb8");
  msg.is_bigendian(0);
  msg.step(static_cast<std::uint32_t>(image.width * 3));
  msg.data().assign(image.data.begin(), image.data.end());
}

}  // namespace

void Camera::Config::Validate() const {
  try {
    camera.Validate();
  } catch (const config::ConfigError& e) {
    Rethrow("camera_", e);
  }
  if (source == "files" && files_dir.empty())
    throw config::ConfigError("files_dir", "must be set when source is files");
  if (motion == "external" && pose.source == "topic" && pose.topic == "camera/pose")
    throw config::ConfigError("pose_topic", "camera/pose is what the camera publishes; name the robot's pose topic");
  if (source == "v4l2" && v4l2_device.empty())
    throw config::ConfigError("v4l2_device", "must be set when source is v4l2");
}

Camera::Camera(const std::string& name, component::Context& context)
    : Component(name, context),
      config_(config::Load<Config>(context.config_root, name)),
      source_([&] {
        try {
          return MakeSource(config_);
        } catch (const config::ConfigError& e) {
          Rethrow((name + ".").c_str(), e);
        }
        return std::unique_ptr<CameraSource>();
      }()),
      world_(world::LoadWorld(context.config_root)),
      viewpoints_(world::LoadViewpoints(world_)),
      motion_noise_(config_.motion_noise_seed, config_.motion_noise_xy_sigma_m, config_.motion_noise_yaw_sigma_rad),
      arrival_(config_.arrival),
      left_image_(participant(), "camera/left/image_raw", dds::Qos::Default().KeepLast(2)),
      right_image_(participant(), "camera/right/image_raw", dds::Qos::Default().KeepLast(2)),
      left_info_(participant(), "camera/left/camera_info", dds::Qos::Default().KeepLast(2)),
      right_info_(participant(), "camera/right/camera_info", dds::Qos::Default().KeepLast(2)),
      pose_(participant(), "camera/pose", dds::Qos::Latched()),
      goto_(participant(), "camera/goto", dds::Qos::Default().KeepLast(10)),
      captures_(status().Counter("captures")),
      commands_(status().Counter("commands")),
      moves_failed_(status().Counter("moves.failed")) {
  // As tf2_ros's broadcasters: dynamic keep last 100; static latched (transient local, keep last 1).
  if (PoseTransform(config_.motion, world_.frame, X_world_camera_commanded_))
    tf_ =
        std::make_unique<dds::Writer<tf2_msgs::msg::TFMessage>>(participant(), "tf", dds::Qos::Default().KeepLast(100));
  if (source_->stereo())
    tf_static_ =
        std::make_unique<dds::Writer<tf2_msgs::msg::TFMessage>>(participant(), "tf_static", dds::Qos::Latched());
  if (source_->scene() && config_.publish_ground_truth)
    ground_truth_ = std::make_unique<dds::Writer<nextview_msgs::msg::GroundTruth>>(participant(), "sim/ground_truth",
                                                                                   dds::Qos::Latched());
  // LoadViewpoints checked that the start viewpoint is one of the set.
  const world::Viewpoint& start = *viewpoints_.Find(world_.start_viewpoint);
  viewpoint_id_ = start.id;
  X_world_camera_commanded_ = start.X_world_camera;
  X_world_camera_true_ = start.X_world_camera;  // the robot starts exactly where it believes it is
  WatchDecoding(goto_, "camera/goto");
  loop().OnData(goto_, [this] { OnCommands(); });
  if (config_.motion == "internal") {
    move_result_writer_ = std::make_unique<dds::Writer<nextview_msgs::msg::MoveResult>>(
        participant(), component::kMoveResultTopic, dds::Qos::Default().KeepLast(10));
  } else {
    move_result_reader_ = std::make_unique<dds::Reader<nextview_msgs::msg::MoveResult>>(
        participant(), component::kMoveResultTopic, dds::Qos::Default().KeepLast(10));
    WatchDecoding(*move_result_reader_, component::kMoveResultTopic);
    loop().OnData(*move_result_reader_, [this] { OnMoveResult(); });
    pose_input_ = std::make_unique<component::CameraPoseInput>(participant(), loop(), status(),
                                                               component::InWorldFrame(config_.pose, world_.frame));
    pose_input_->OnUpdate([this] { OnMeasuredPose(); });
  }
  OnReset([this] {
    pending_command_.reset();
    arrival_.ClearGoal();
  });
  if (config_.rate_hz > 0)
    loop().Every(std::chrono::duration_cast<dds::WaitSetLoop::Clock::duration>(
                     std::chrono::duration<double>(1.0 / config_.rate_hz)),
                 [this] { CaptureAndPublish(); });
  log().info("camera: source {}, {} viewpoints, starting at viewpoint {}", config_.source,
             viewpoints_.viewpoints.size(), viewpoint_id_);
}

Camera::~Camera() = default;

void Camera::Run() {
  struct ThreadScope {
    CameraSource& source;
    explicit ThreadScope(CameraSource& s) : source(s) { source.BeginThread(); }
    ~ThreadScope() { source.EndThread(); }
  } scope(*source_);
  if (tf_static_) {
    builtin_interfaces::msg::Time stamp;
    component::StampNow(stamp);
    tf_static_->Write(ToTfMessage(StereoTransform(source_->calibration()), stamp));
  }
  if (config_.capture_at_start && pose_input_) {
    capture_when_pose_known_ = true;  // where the robot holds the camera is not known yet
  } else if (config_.capture_at_start) {
    CaptureAndPublish();  // one capture at start: late joiners get the pose (and ground truth) latched
  } else {
    PublishPose();  // the first capture waits for a command; the pose and ground truth are latched now
  }
  loop().Run();
}

void Camera::OnCommands() {
  goto_.TakeAll([this](const nextview_msgs::msg::ViewpointCommand& command, const auto&) {
    commands_.fetch_add(1);
    Eigen::Isometry3d X_world_target;
    if (command.viewpoint_id() == kCustomViewpoint) {
      const auto& p = command.target().position();
      const auto& o = command.target().orientation();
      const Eigen::Vector3d position(p.x(), p.y(), p.z());
      const Eigen::Vector4d q(o.w(), o.x(), o.y(), o.z());
      if (auto problem = CheckTargetPose(position, q)) {
        status().Reject("bad_target", *problem + " (command " + std::to_string(command.sequence_number()) + ")");
        return;
      }
      X_world_target = Eigen::Translation3d(position) * Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized();
    } else {
      const auto id = command.viewpoint_id();
      const world::Viewpoint* viewpoint = viewpoints_.Find(id);
      if (!viewpoint) {
        status().Reject("unknown_viewpoint", "viewpoint " + std::to_string(id) + " is not one of the world's " +
                                                 std::to_string(viewpoints_.viewpoints.size()) + " or " +
                                                 std::to_string(kCustomViewpoint) + " (custom target)");
        return;
      }
      X_world_target = viewpoint->X_world_camera;
    }
    viewpoint_id_ = command.viewpoint_id();
    if (!pose_input_) return MoveItself(command, X_world_target);
    // The robot moves (the planner sent it the same goal): capture once it is there.
    pending_command_ = command;
    arrival_.SetGoal(X_world_target);
    OnMeasuredPose();
  });
}

void Camera::MoveItself(const nextview_msgs::msg::ViewpointCommand& command, const Eigen::Isometry3d& X_world_target) {
  // A command to where the robot already is moves nothing: no new motion noise.
  const bool moves = !X_world_target.isApprox(X_world_camera_commanded_, 1e-12);
  X_world_camera_commanded_ = X_world_target;
  // Only the simulated robot has a true pose apart from the believed one (DESIGN.md §3).
  if (moves) X_world_camera_true_ = source_->scene() ? motion_noise_.Apply(X_world_target) : X_world_target;
  nextview_msgs::msg::MoveResult result;
  component::StampNow(result.header().stamp());
  result.goal_sequence(command.sequence_number());
  result.goal_stamp(command.header().stamp());
  result.success(true);
  move_result_writer_->Write(result);
  CaptureAndPublish();
}

void Camera::OnMeasuredPose() {
  const auto latest = pose_input_->Latest();
  if (!latest) return;
  // The measured pose is the camera's belief and, in simulation, where it renders from.
  X_world_camera_commanded_ = latest->first;
  X_world_camera_true_ = latest->first;
  arrival_.AddPose(latest->first, latest->second);
  if (capture_when_pose_known_) {
    capture_when_pose_known_ = false;
    CaptureAndPublish();
  }
  if (pending_command_ && arrival_.Arrived()) {
    pending_command_.reset();
    arrival_.ClearGoal();
    CaptureAndPublish();
  }
}

void Camera::OnMoveResult() {
  move_result_reader_->TakeAll([this](const nextview_msgs::msg::MoveResult& result, const auto&) {
    if (!pending_command_) return;
    if (!component::Answers(result, *pending_command_)) return;
    if (!result.success()) {
      moves_failed_.fetch_add(1);
      log().warn("camera: the robot did not reach the goal of command {}: {}", pending_command_->sequence_number(),
                 result.message());
      pending_command_.reset();
      arrival_.ClearGoal();
      return;
    }
    // The robot says it is there and still: capture from the pose measured now.
    if (!pose_input_->Latest()) return;  // no pose yet: the arrival check captures with the first
    pending_command_.reset();
    arrival_.ClearGoal();
    OnMeasuredPose();
    CaptureAndPublish();
  });
}

void Camera::CaptureAndPublish() {
  const StereoImages images = source_->Capture(X_world_camera_true_);
  builtin_interfaces::msg::Time stamp;
  component::StampNow(stamp);
  const auto& calibration = source_->calibration();

  FillImage(images.left, kLeftOpticalFrame, stamp, image_msg_);
  left_image_.Write(image_msg_);
  auto info = MakeCameraInfo(calibration, false);
  info.header().stamp(stamp);
  left_info_.Write(info);
  if (source_->stereo()) {
    FillImage(images.right, kRightOpticalFrame, stamp, image_msg_);
    right_image_.Write(image_msg_);
    info = MakeCameraInfo(calibration, true);
    info.header().stamp(stamp);
    right_info_.Write(info);
  }
  PublishPose(&stamp);
  captures_.fetch_add(1);
}

void Camera::PublishPose(const builtin_interfaces::msg::Time* capture_stamp) {
  geometry_msgs::msg::PoseStamped pose;
  pose.header().frame_id(world_.frame);
  if (capture_stamp) {
    pose.header().stamp(*capture_stamp);
  } else {
    component::StampNow(pose.header().stamp());
  }
  pose.pose() = convert::ToPoseMsg(X_world_camera_commanded_);
  pose_.Write(pose);
  if (tf_)
    tf_->Write(
        ToTfMessage(*PoseTransform(config_.motion, world_.frame, X_world_camera_commanded_), pose.header().stamp()));
  // Again with every capture, not only at the start: a late joiner relies on the latched
  // sample alone, and Fast DDS 2.9 rarely (about 1 episode in 500) never delivers it, not even
  // to a reader created later (eProsima/Fast-DDS#3822 reports the same).
  if (ground_truth_) PublishGroundTruth(pose.header().stamp());
}

void Camera::PublishGroundTruth(const builtin_interfaces::msg::Time& stamp) {
  const sim::Scene& scene = *source_->scene();
  nextview_msgs::msg::GroundTruth truth;
  truth.header().frame_id(world_.frame);
  truth.header().stamp(stamp);
  truth.scene_name(scene.name);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    nextview_msgs::msg::GroundTruthObject object;
    object.instance_id(static_cast<std::uint32_t>(i + 1));
    object.class_id(static_cast<std::uint16_t>(scene.objects[i].class_id));
    object.class_name(scene.objects[i].class_name);
    object.pose() = convert::ToPoseMsg(scene.objects[i].X_world_object);
    truth.objects().push_back(std::move(object));
  }
  ground_truth_->Write(truth);
}

}  // namespace nextview::camera
