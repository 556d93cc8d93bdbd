// The camera component over a real DDS domain (in-process: one participant, the component's
// Run() on a thread), and its start-up failure as a child process. Domains 171-176, 177, 133 and 135.
#include "components/camera/camera.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "common/convert/msg_convert.hpp"
#include "common/sim/rng.hpp"
#include "dds_test_util.hpp"
#include "process.hpp"
#include "tf2_msgs/msg/TFMessage.h"

namespace nextview::camera {
namespace {

using namespace std::chrono_literals;
using geometry_msgs::msg::PoseStamped;
using nextview_msgs::msg::GroundTruth;
using nextview_msgs::msg::ViewpointCommand;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;

constexpr std::uint64_t kDbSeed = 2010;

/// The tests' small database (kitchen-fig4's 9 classes), built once into the build tree;
/// ctest runs tests as parallel processes, so it is built aside and moved into place.
std::string TestDatabaseDir() {
  static const std::string cached_dir = [] {
    const std::filesystem::path dir = NEXTVIEW_CAMERA_TEST_CACHE;
    sim::DatabaseOptions options;
    options.only_classes = sim::KitchenFig4ClassNames();
    if (!sim::LoadCachedDatabase(kDbSeed, dir, options)) {
      const std::filesystem::path temp = dir.string() + ".tmp" + std::to_string(::getpid());
      std::filesystem::remove_all(temp);
      sim::BuildDatabase(kDbSeed, temp, options);
      std::error_code ec;
      if (!sim::LoadCachedDatabase(kDbSeed, dir, options)) std::filesystem::remove_all(dir, ec);
      std::filesystem::rename(temp, dir, ec);
      if (ec) std::filesystem::remove_all(temp, ec);  // another process won the race
    }
    return dir.string();
  }();
  return cached_dir;
}

YAML::Node SimConfig() {
  YAML::Node root;
  root["camera"]["source"] = "sim";
  root["camera"]["database_dir"] = TestDatabaseDir();
  root["camera"]["database_seed"] = kDbSeed;
  root["camera"]["database_classes"] = sim::KitchenFig4ClassNames();
  root["camera"]["scene"] = "kitchen-fig4";
  root["camera"]["rate_hz"] = 0;  // captures on command only
  return root;
}

double Stamp(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }
bool SameStamp(const builtin_interfaces::msg::Time& a, const builtin_interfaces::msg::Time& b) {
  return a.sec() == b.sec() && a.nanosec() == b.nanosec();
}

Eigen::Isometry3d FromPose(const geometry_msgs::msg::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position().x(), p.position().y(), p.position().z());
  X.linear() = Eigen::Quaterniond(p.orientation().w(), p.orientation().x(), p.orientation().y(), p.orientation().z())
                   .toRotationMatrix();
  return X;
}
bool Near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return a.isApprox(b, 1e-9); }

/// A camera with its Run() on a thread, and readers of everything it publishes.
struct Rig {
  explicit Rig(int domain, const YAML::Node& root)
      : participant(test::DomainConfig(domain), "camera_test"),
        root_(root),
        context{participant, root_},
        camera(std::make_unique<Camera>("camera", context)),
        left(participant, "camera/left/image_raw", dds::Qos::Default().KeepLast(10)),
        right(participant, "camera/right/image_raw", dds::Qos::Default().KeepLast(10)),
        left_info(participant, "camera/left/camera_info", dds::Qos::Default().KeepLast(10)),
        right_info(participant, "camera/right/camera_info", dds::Qos::Default().KeepLast(10)),
        pose(participant, "camera/pose", dds::Qos::Latched().KeepLast(10)),
        commands(participant, "camera/goto", dds::Qos::Default().KeepLast(10)) {
    EXPECT_TRUE(left.WaitForMatched(1, 5s));
    EXPECT_TRUE(pose.WaitForMatched(1, 5s));
    EXPECT_TRUE(commands.WaitForMatched(1, 5s));
    thread = std::thread([this] {
      try {
        camera->Run();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "camera failed: " << e.what();
      }
    });
  }
  ~Rig() {
    camera->Stop();
    thread.join();
    camera.reset();
  }
  std::uint64_t Count(const std::string& counter) { return camera->status().Counter(counter).load(); }
  bool WaitCount(const std::string& counter, std::uint64_t n, std::chrono::milliseconds timeout = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (Count(counter) < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
  void Send(std::uint32_t viewpoint_id, std::uint64_t sequence) {
    ViewpointCommand command;
    command.sequence_number(sequence);
    command.viewpoint_id(viewpoint_id);
    commands.Write(command);
  }
  /// One capture, as received: everything with the stamp of the first pose matching `predicate`.
  struct Capture {
    PoseStamped pose;
    std::optional<Image> left, right;
    std::optional<CameraInfo> left_info, right_info;
  };
  template <class Pred>
  std::optional<Capture> WaitCapture(Pred&& pose_matches, bool stereo = true, std::chrono::milliseconds timeout = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::optional<Capture> capture;
    while (std::chrono::steady_clock::now() < deadline) {
      pose.TakeAll([&](const PoseStamped& p, const auto&) {
        if (!capture && pose_matches(p)) capture = Capture{p, {}, {}, {}, {}};
      });
      left.TakeAll([&](const Image& m, const auto&) { images_left.push_back(m); });
      right.TakeAll([&](const Image& m, const auto&) { images_right.push_back(m); });
      left_info.TakeAll([&](const CameraInfo& m, const auto&) { infos_left.push_back(m); });
      right_info.TakeAll([&](const CameraInfo& m, const auto&) { infos_right.push_back(m); });
      if (capture) {
        const auto& stamp = capture->pose.header().stamp();
        for (const auto& m : images_left)
          if (SameStamp(m.header().stamp(), stamp)) capture->left = m;
        for (const auto& m : images_right)
          if (SameStamp(m.header().stamp(), stamp)) capture->right = m;
        for (const auto& m : infos_left)
          if (SameStamp(m.header().stamp(), stamp)) capture->left_info = m;
        for (const auto& m : infos_right)
          if (SameStamp(m.header().stamp(), stamp)) capture->right_info = m;
        if (capture->left && capture->left_info && (!stereo || (capture->right && capture->right_info))) return capture;
      }
      std::this_thread::sleep_for(5ms);
    }
    return capture;
  }

  dds::Participant participant;
  YAML::Node root_;
  component::Context context;
  std::unique_ptr<Camera> camera;
  dds::Reader<Image> left, right;
  dds::Reader<CameraInfo> left_info, right_info;
  dds::Reader<PoseStamped> pose;
  dds::Writer<ViewpointCommand> commands;
  std::vector<Image> images_left, images_right;
  std::vector<CameraInfo> infos_left, infos_right;
  std::thread thread;
};

/// The robot's side of motion external: /tf with the camera's pose, and move results.
struct RobotPeer {
  explicit RobotPeer(dds::Participant& participant)
      : tf(participant, "tf", dds::Qos::Default().KeepLast(100)),
        move_results(participant, component::kMoveResultTopic, dds::Qos::Default().KeepLast(10)) {}
  void Publish(const Eigen::Isometry3d& X_world_camera) {
    geometry_msgs::msg::TransformStamped t;
    component::StampNow(t.header().stamp());
    t.header().frame_id("world");
    t.child_frame_id("camera_left_optical");
    const auto pose = convert::ToPoseMsg(X_world_camera);
    t.transform().translation().x(pose.position().x());
    t.transform().translation().y(pose.position().y());
    t.transform().translation().z(pose.position().z());
    t.transform().rotation(pose.orientation());
    tf2_msgs::msg::TFMessage msg;
    msg.transforms().push_back(t);
    tf.Write(msg);
  }
  /// Moves from a to b in `steps` poses 20 ms apart, then holds b for `hold`.
  void Move(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, int steps, std::chrono::milliseconds hold) {
    const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
    for (int i = 1; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = (1 - s) * a.translation() + s * b.translation();
      X.linear() = qa.slerp(s, qb).toRotationMatrix();
      Publish(X);
      std::this_thread::sleep_for(20ms);
    }
    for (auto end = std::chrono::steady_clock::now() + hold; std::chrono::steady_clock::now() < end;) {
      Publish(b);
      std::this_thread::sleep_for(20ms);
    }
  }
  dds::Writer<tf2_msgs::msg::TFMessage> tf;
  dds::Writer<nextview_msgs::msg::MoveResult> move_results;
};

// With motion external the camera captures a command only once the robot has brought it
// there (the measured pose near the goal and still), renders from and publishes the measured
// pose, and drops a command whose move the robot reports failed.
TEST(CameraComponent, ExternalMotionCapturesAfterArrivalFromTheMeasuredPose) {
  YAML::Node root = SimConfig();
  root["camera"]["motion"] = "external";
  Rig rig(177, root);
  RobotPeer robot(rig.participant);
  ASSERT_TRUE(robot.tf.WaitForMatched(1, 5s));
  ASSERT_TRUE(robot.move_results.WaitForMatched(1, 5s));
  const auto& viewpoints = rig.camera->viewpoints();
  const Eigen::Isometry3d six = viewpoints[5].X_world_camera;
  // The robot stands at viewpoint 6: the start capture waits for that pose, then is taken.
  EXPECT_FALSE(rig.WaitCapture([](const PoseStamped&) { return true; }, false, 500ms));
  robot.Move(six, six, 1, 200ms);
  ASSERT_TRUE(rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), six); }, false));
  rig.images_left.clear();

  // Command viewpoint 5; the robot takes 0.8 s and stops 1 cm off: captured from there.
  rig.Send(5, 1);
  Eigen::Isometry3d arrived = viewpoints[4].X_world_camera;
  arrived.translation().x() += 0.01;
  std::thread move([&] { robot.Move(six, arrived, 40, 600ms); });
  const auto started = std::chrono::steady_clock::now();
  const auto capture =
      rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), arrived); }, true, 10s);
  move.join();
  ASSERT_TRUE(capture);
  EXPECT_GE(std::chrono::steady_clock::now() - started, 800ms + 300ms);  // the move and the settle time
  EXPECT_EQ(rig.images_left.size(), 1u) << "one capture, after arrival, none on the way";

  // A move the robot reports failed is not captured.
  rig.images_left.clear();
  rig.Send(3, 2);
  nextview_msgs::msg::MoveResult failed;
  failed.goal_sequence(2);
  failed.success(false);
  failed.message("joint limit");
  robot.move_results.Write(failed);
  ASSERT_TRUE(rig.WaitCount("moves.failed", 1));
  robot.Move(arrived, viewpoints[2].X_world_camera, 5, 600ms);  // even if it then gets there
  EXPECT_FALSE(rig.WaitCapture([](const PoseStamped&) { return true; }, true, 300ms));
}

std::size_t DistinctValues(const Image& image) {
  return std::set<std::uint8_t>(image.data().begin(), image.data().end()).size();
}

TEST(CameraMotionNoise, IsSeededAndHasTheConfiguredSpread) {
  const Eigen::Isometry3d X_commanded = sim::LookAt({0.8, 0, 0.6}, {0, 0, 0.05});
  MotionNoise a(7, 0.0168, 0.019), b(7, 0.0168, 0.019);
  double sum_x2 = 0, sum_y2 = 0, sum_yaw2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d X = a.Apply(X_commanded);
    ASSERT_TRUE(X.isApprox(b.Apply(X_commanded), 0.0));
    const Eigen::Vector3d d = X.translation() - X_commanded.translation();
    EXPECT_DOUBLE_EQ(d.z(), 0.0);
    sum_x2 += d.x() * d.x();
    sum_y2 += d.y() * d.y();
    // The yaw error is a rotation about world z: the optical axis keeps its elevation.
    const Eigen::Matrix3d R = X.linear() * X_commanded.linear().transpose();
    EXPECT_NEAR(R(2, 2), 1.0, 1e-12);
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    sum_yaw2 += yaw * yaw;
  }
  EXPECT_NEAR(std::sqrt(sum_x2 / n), 0.0168, 0.0168 * 0.06);
  EXPECT_NEAR(std::sqrt(sum_y2 / n), 0.0168, 0.0168 * 0.06);
  EXPECT_NEAR(std::sqrt(sum_yaw2 / n), 0.019, 0.019 * 0.06);
  MotionNoise none(7, 0.0, 0.0);
  EXPECT_TRUE(none.Apply(X_commanded).isApprox(X_commanded, 1e-15));
}

TEST(CameraTargetPose, RejectsNanAndNonUnitQuaternions) {
  EXPECT_FALSE(CheckTargetPose({0.1, 0.2, 0.3}, {1, 0, 0, 0}));
  EXPECT_TRUE(CheckTargetPose({NAN, 0, 0}, {1, 0, 0, 0}));
  EXPECT_TRUE(CheckTargetPose({0, 0, 0}, {NAN, 0, 0, 0}));
  EXPECT_TRUE(CheckTargetPose({0, 0, 0}, {0.5, 0, 0, 0}));
  EXPECT_TRUE(CheckTargetPose({0, 0, 0}, {0, 0, 0, 0}));
}

TEST(CameraConfig, BadValuesNameTheField) {
  YAML::Node root;
  root["camera"]["viewpoint_start_viewpoint"] = 6;  // a world option (world.start_viewpoint), not the camera's
  try {
    config::Load<Camera::Config>(root, "camera");
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "camera.viewpoint_start_viewpoint");
  }
  root["camera"].remove("viewpoint_start_viewpoint");
  root["camera"]["rate_hz"] = -1;
  EXPECT_THROW(config::Load<Camera::Config>(root, "camera"), config::ConfigError);
  root["camera"]["rate_hz"] = 0;
  root["camera"]["source"] = "files";
  EXPECT_THROW(config::Load<Camera::Config>(root, "camera"), config::ConfigError);
}

TEST(CameraComponent, CapturesAtTheCommandedViewpointWithOneStamp) {
  Rig rig(171, SimConfig());
  const auto& viewpoints = rig.camera->viewpoints();
  ASSERT_EQ(viewpoints.size(), 8u);
  // The start capture: viewpoint 6, latched.
  auto start =
      rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), viewpoints[5].X_world_camera); },
                      /*stereo=*/false);
  ASSERT_TRUE(start);

  rig.Send(3, 1);
  auto capture =
      rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), viewpoints[2].X_world_camera); });
  ASSERT_TRUE(capture);
  EXPECT_EQ(capture->pose.header().frame_id(), "world");
  ASSERT_TRUE(capture->left && capture->right && capture->left_info && capture->right_info);
  EXPECT_GT(Stamp(capture->pose.header().stamp()), Stamp(start->pose.header().stamp()));
  for (const Image* image : {&*capture->left, &*capture->right}) {
    EXPECT_EQ(image->width(), 640u);
    EXPECT_EQ(image->height(), 480u);
    EXPECT_EQ(image->encoding(), "rgb8");
    EXPECT_EQ(image->step(), 640u * 3);
    ASSERT_EQ(image->data().size(), 640u * 480 * 3);
    EXPECT_GT(DistinctValues(*image), 100u);  // a rendered table with objects, not a blank frame
  }
  EXPECT_EQ(capture->left->header().frame_id(), "camera_left_optical");
  EXPECT_EQ(capture->right->header().frame_id(), "camera_right_optical");
  EXPECT_NE(capture->left->data(), capture->right->data());
  const auto& li = *capture->left_info;
  const auto& ri = *capture->right_info;
  EXPECT_EQ(li.distortion_model(), "plumb_bob");
  EXPECT_EQ(li.d(), std::vector<double>(5, 0.0));
  EXPECT_DOUBLE_EQ(li.k()[0], 525.0);
  EXPECT_DOUBLE_EQ(li.k()[2], 319.5);
  EXPECT_DOUBLE_EQ(li.k()[8], 1.0);
  EXPECT_DOUBLE_EQ(li.r()[0] + li.r()[4] + li.r()[8], 3.0);
  EXPECT_DOUBLE_EQ(li.p()[3], 0.0);
  EXPECT_DOUBLE_EQ(ri.p()[3], -525.0 * 0.12);
  EXPECT_EQ(ri.header().frame_id(), "camera_right_optical");

  // Ground truth, latched and written again with every capture: a reader that joins late gets
  // the latest capture's.
  dds::Reader<GroundTruth> truth(rig.participant, "sim/ground_truth", dds::Qos::Latched());
  const auto gt = truth.WaitTakeOne(10s);
  ASSERT_TRUE(gt);
  EXPECT_EQ(gt->scene_name(), "kitchen-fig4");
  ASSERT_EQ(gt->objects().size(), 11u);
  EXPECT_EQ(gt->objects()[0].instance_id(), 1u);
  EXPECT_EQ(gt->header().frame_id(), "world");
  EXPECT_TRUE(SameStamp(gt->header().stamp(), capture->pose.header().stamp()));
}

/// The camera's transforms: /tf (volatile, as tf2_ros) and /tf_static (latched).
struct TfReaders {
  explicit TfReaders(dds::Participant& participant)
      : tf(participant, "tf", dds::Qos::Default().KeepLast(100)),
        tf_static(participant, "tf_static", dds::Qos::Latched()) {}
  dds::Reader<tf2_msgs::msg::TFMessage> tf, tf_static;
};

void ExpectStereoTransform(dds::Reader<tf2_msgs::msg::TFMessage>& tf_static) {
  const auto stereo = tf_static.WaitTakeOne(10s);
  ASSERT_TRUE(stereo);
  ASSERT_EQ(stereo->transforms().size(), 1u);
  const auto& t = stereo->transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "camera_left_optical");
  EXPECT_EQ(t.child_frame_id(), "camera_right_optical");
  EXPECT_DOUBLE_EQ(t.transform().translation().x(), sim::StereoCameraConfig{}.baseline_m);  // P[3] = -fx * baseline
  EXPECT_DOUBLE_EQ(t.transform().translation().y(), 0.0);
  EXPECT_DOUBLE_EQ(t.transform().rotation().w(), 1.0);
}

// A camera that moves itself puts each pose on /tf (world frame -> the images' frame) with the
// capture's stamp, and the stereo pair's transform on /tf_static. Domain 133 (the assigned
// 232-239 minus 100: Fast DDS computes ports only up to 232).
TEST(CameraComponent, InternalMotionPublishesItsFramesOnTf) {
  YAML::Node root = SimConfig();
  root["world"]["frame"] = "lab";
  Rig rig(133, root);
  TfReaders readers(rig.participant);
  ASSERT_TRUE(readers.tf.WaitForMatched(1, 5s));
  ExpectStereoTransform(readers.tf_static);
  rig.Send(3, 1);
  const Eigen::Isometry3d three = rig.camera->viewpoints()[2].X_world_camera;
  const auto capture = rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), three); });
  ASSERT_TRUE(capture && capture->left && capture->right);
  EXPECT_EQ(capture->left->header().frame_id(), "camera_left_optical");
  EXPECT_EQ(capture->right->header().frame_id(), "camera_right_optical");
  std::optional<geometry_msgs::msg::TransformStamped> at_capture;
  for (auto deadline = std::chrono::steady_clock::now() + 10s;
       !at_capture && std::chrono::steady_clock::now() < deadline;)
    if (const auto msg = readers.tf.WaitTakeOne(100ms))
      for (const auto& t : msg->transforms())
        if (SameStamp(t.header().stamp(), capture->pose.header().stamp())) at_capture = t;
  ASSERT_TRUE(at_capture);
  EXPECT_EQ(at_capture->header().frame_id(), "lab");
  EXPECT_EQ(at_capture->child_frame_id(), capture->left->header().frame_id());
  EXPECT_TRUE(Near(convert::FromTransformMsg(at_capture->transform()), three));
}

// On a robot the robot's chain gives world -> left optical: the camera has no /tf writer at
// all (a second parent would break the tree), only the stereo pair on /tf_static. Domain 135.
TEST(CameraComponent, ExternalMotionLeavesTheCameraPoseToTheRobotsTf) {
  YAML::Node root = SimConfig();
  root["camera"]["motion"] = "external";
  Rig rig(135, root);
  TfReaders readers(rig.participant);
  ExpectStereoTransform(readers.tf_static);
  EXPECT_FALSE(readers.tf.WaitForMatched(1, 500ms));
}

TEST(CameraComponent, RejectsUnknownViewpointsAndBadTargetsAndCarriesOn) {
  Rig rig(172, SimConfig());
  ASSERT_TRUE(rig.WaitCount("captures", 1));
  rig.Send(99, 1);
  ASSERT_TRUE(rig.WaitCount("rejected.unknown_viewpoint", 1));
  ViewpointCommand bad;
  bad.sequence_number(2);
  bad.viewpoint_id(kCustomViewpoint);
  bad.target().position().x(NAN);
  bad.target().orientation().w(1.0);
  rig.commands.Write(bad);
  ASSERT_TRUE(rig.WaitCount("rejected.bad_target", 1));
  bad.target().position().x(0.5);
  bad.target().orientation().w(0.5);  // not a unit quaternion
  rig.commands.Write(bad);
  ASSERT_TRUE(rig.WaitCount("rejected.bad_target", 2));
  EXPECT_EQ(rig.Count("captures"), 1u);  // nothing captured for them
  EXPECT_EQ(rig.camera->status().errors_total(), 3u);
  EXPECT_NE(rig.camera->status().last_error().find("unit quaternion"), std::string::npos);

  rig.Send(2, 3);
  const auto& vp2 = rig.camera->viewpoints()[1].X_world_camera;
  auto capture = rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), vp2); });
  ASSERT_TRUE(capture);
  EXPECT_TRUE(capture->left && capture->right);

  // A custom target pose: published as commanded.
  ViewpointCommand custom;
  custom.sequence_number(4);
  custom.viewpoint_id(kCustomViewpoint);
  const Eigen::Isometry3d X_target = sim::LookAt({0.0, -0.9, 0.5}, {0, 0, 0});
  const Eigen::Quaterniond q(X_target.rotation());
  custom.target().position().x(X_target.translation().x());
  custom.target().position().y(X_target.translation().y());
  custom.target().position().z(X_target.translation().z());
  custom.target().orientation().w(q.w());
  custom.target().orientation().x(q.x());
  custom.target().orientation().y(q.y());
  custom.target().orientation().z(q.z());
  rig.commands.Write(custom);
  capture = rig.WaitCapture([&](const PoseStamped& p) { return FromPose(p.pose()).isApprox(X_target, 1e-9); });
  ASSERT_TRUE(capture);
  EXPECT_EQ(rig.Count("captures"), 3u);
}

TEST(CameraComponent, StreamsAtRateHzFromWhereItStands) {
  auto root = SimConfig();
  root["camera"]["rate_hz"] = 10.0;
  root["camera"]["camera_width"] = 160;
  root["camera"]["camera_height"] = 120;
  root["camera"]["camera_cx"] = 79.5;
  root["camera"]["camera_cy"] = 59.5;
  root["camera"]["camera_fx"] = 131.25;
  root["camera"]["camera_fy"] = 131.25;
  Rig rig(175, root);
  ASSERT_TRUE(rig.WaitCount("captures", 6, 10s));
  const auto& vp6 = rig.camera->viewpoints()[5].X_world_camera;
  std::vector<double> stamps;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (stamps.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    rig.pose.TakeAll([&](const PoseStamped& p, const auto&) {
      EXPECT_TRUE(Near(FromPose(p.pose()), vp6));
      stamps.push_back(Stamp(p.header().stamp()));
    });
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GE(stamps.size(), 3u);
  for (std::size_t i = 1; i < stamps.size(); ++i) EXPECT_GT(stamps[i], stamps[i - 1]);
  const auto image = rig.left.WaitTakeOne(5s);
  ASSERT_TRUE(image);
  EXPECT_EQ(image->width(), 160u);
}

/// A seeded RGB pattern, as a PNG on disk, and the same pixels as a message would carry them.
std::vector<std::uint8_t> WritePattern(const std::filesystem::path& path, int width, int height, std::uint64_t seed) {
  sim::Rng rng(seed);
  cv::Mat bgr(height, width, CV_8UC3);
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const auto r = static_cast<std::uint8_t>(rng.Int(256)), g = static_cast<std::uint8_t>(rng.Int(256)),
                 b = static_cast<std::uint8_t>(rng.Int(256));
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(b, g, r);
      rgb.insert(rgb.end(), {r, g, b});
    }
  EXPECT_TRUE(cv::imwrite(path.string(), bgr));
  return rgb;
}

TEST(CameraComponent, FilesSourcePublishesTheFilesInOrder) {
  const auto dir = std::filesystem::temp_directory_path() / ("nextview_camera_files_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::map<std::string, std::vector<std::uint8_t>> pixels;
  for (const char* pair : {"000", "001"})
    for (const char* side : {"left", "right"}) {
      const std::string name = std::string(pair) + "_" + side;
      pixels[name] = WritePattern(dir / (name + ".png"), 64, 48, std::hash<std::string>{}(name));
    }
  std::ofstream(dir / "calibration.yaml")
      << "width: 64\nheight: 48\nfx: 50\nfy: 50\ncx: 31.5\ncy: 23.5\nbaseline_m: 0.1\n";

  YAML::Node root;
  root["camera"]["source"] = "files";
  root["camera"]["files_dir"] = dir.string();
  {
    Rig rig(173, root);
    const auto& viewpoints = rig.camera->viewpoints();
    auto first =
        rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), viewpoints[5].X_world_camera); });
    ASSERT_TRUE(first && first->left && first->right);
    EXPECT_EQ(first->left->data(), pixels["000_left"]);
    EXPECT_EQ(first->right->data(), pixels["000_right"]);
    EXPECT_EQ(first->left->width(), 64u);
    EXPECT_DOUBLE_EQ(first->right_info->p()[3], -50.0 * 0.1);
    EXPECT_DOUBLE_EQ(first->left_info->k()[2], 31.5);

    rig.Send(1, 1);
    auto second =
        rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), viewpoints[0].X_world_camera); });
    ASSERT_TRUE(second && second->left && second->right);
    EXPECT_EQ(second->left->data(), pixels["001_left"]);
    EXPECT_EQ(second->right->data(), pixels["001_right"]);

    rig.Send(2, 2);  // after the last pair: the first again
    auto third =
        rig.WaitCapture([&](const PoseStamped& p) { return Near(FromPose(p.pose()), viewpoints[1].X_world_camera); });
    ASSERT_TRUE(third && third->left);
    EXPECT_EQ(third->left->data(), pixels["000_left"]);
  }
  std::filesystem::remove_all(dir);
}

TEST(CameraComponent, FilesSourceWithoutImagesFailsAtStartUp) {
  const auto dir = std::filesystem::temp_directory_path() / ("nextview_camera_empty_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "calibration.yaml") << "width: 64\nheight: 48\n";
  YAML::Node root;
  root["camera"]["source"] = "files";
  root["camera"]["files_dir"] = dir.string();
  dds::Participant participant(test::DomainConfig(174), "camera_test");
  component::Context context{participant, root};
  try {
    Camera camera("camera", context);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no *_left.png"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(CameraProcess, V4l2WithoutDeviceExitsWithStatus1AndSaysWhy) {
  test::Process p({NEXTVIEW_BINARY, "run", "camera", "--set", "dds.domain_id=176", "--set", "camera.source=v4l2",
                   "--set", "camera.v4l2_device=/dev/nextview-no-such-camera"});
  const auto code = p.Wait(30s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 1);
  EXPECT_NE(p.Stderr().find("cannot open video device '/dev/nextview-no-such-camera'"), std::string::npos)
      << p.Stderr();
}

}  // namespace
}  // namespace nextview::camera
