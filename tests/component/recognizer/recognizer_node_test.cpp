// The recognizer node over real DDS domains 190-192 (the assigned 240-249 are above Fast DDS's limit of 232): rendered
// stereo pairs in, a Measurement and a point cloud out; every bad-input case skipped, counted by reason, and the node
// carries on. In-process: one participant, the node's Run() on a thread.
#include "components/recognizer/recognizer_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "common/convert/msg_convert.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"
#include "dds_test_util.hpp"

namespace nextview::recognizer {
namespace {

using namespace std::chrono_literals;
using geometry_msgs::msg::PoseStamped;
using nextview_msgs::msg::Measurement;
using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;
using sensor_msgs::msg::PointCloud2;

constexpr std::uint64_t kDbSeed = 2010;

/// Kitchen-fig4's classes, built once into the build tree (built aside, moved into place:
/// ctest runs tests as parallel processes).
const std::string& TestDatabaseDir() {
  static const std::string cached_dir = [] {
    const std::filesystem::path dir = NEXTVIEW_RECOGNIZER_TEST_CACHE;
    sim::DatabaseOptions options;
    options.only_classes = sim::KitchenFig4ClassNames();
    if (!sim::LoadCachedDatabase(kDbSeed, dir, options)) {
      const std::filesystem::path temp = dir.string() + ".tmp" + std::to_string(::getpid());
      std::filesystem::remove_all(temp);
      sim::BuildDatabase(kDbSeed, temp, options);
      std::error_code ec;
      if (!sim::LoadCachedDatabase(kDbSeed, dir, options)) std::filesystem::remove_all(dir, ec);
      std::filesystem::rename(temp, dir, ec);
      if (ec) std::filesystem::remove_all(temp, ec);
    }
    return dir.string();
  }();
  return cached_dir;
}

/// A rendered stereo frame of kitchen-fig4 from viewpoint 6, as the camera would send it.
struct Frame {
  Image left, right;
  CameraInfo left_info, right_info;
  PoseStamped pose;
};

const Frame& KitchenFrame() {
  static const Frame frame = [] {
    sim::DatabaseOptions options;
    options.only_classes = sim::KitchenFig4ClassNames();
    const auto db = sim::BuildDatabase(kDbSeed, TestDatabaseDir(), options);
    sim::Renderer renderer(db);
    const sim::StereoCameraConfig camera;
    const auto viewpoint = sim::MakeViewpoints({})[5];
    const auto stereo = renderer.RenderStereo(sim::KitchenFig4(db), viewpoint.X_world_camera, camera, 1, false);
    Frame f;
    auto fill = [](const sim::ImageU8& rgb, Image& msg, const char* frame_id) {
      msg.header().frame_id(frame_id);
      msg.width(static_cast<std::uint32_t>(rgb.width));
      msg.height(static_cast<std::uint32_t>(rgb.height));
      msg.encoding("rgb8");
      msg.step(static_cast<std::uint32_t>(rgb.width * 3));
      msg.data().assign(rgb.data.begin(), rgb.data.end());
    };
    fill(stereo.left.rgb, f.left, "camera_left_optical");
    fill(stereo.right.rgb, f.right, "camera_right_optical");
    for (CameraInfo* info : {&f.left_info, &f.right_info}) {
      const bool right = info == &f.right_info;
      info->width(640);
      info->height(480);
      info->k({camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1});
      info->p({camera.fx, 0, camera.cx, right ? -camera.fx * camera.baseline_m : 0.0, 0, camera.fy, camera.cy, 0, 0, 0,
               1, 0});
    }
    f.pose.header().frame_id("world");
    f.pose.pose(convert::ToPoseMsg(viewpoint.X_world_camera));
    return f;
  }();
  return frame;
}

struct Rig {
  explicit Rig(int domain)
      : participant(test::DomainConfig(domain), "recognizer_test"),
        root([] {
          YAML::Node r;
          r["recognizer"]["database_dir"] = TestDatabaseDir();
          r["recognizer"]["database_classes"] = sim::KitchenFig4ClassNames();
          r["recognizer"]["pair_timeout_s"] = 0.3;
          return r;
        }()),
        context{participant, root},
        node(std::make_unique<RecognizerNode>("recognizer", context)),
        left(participant, "camera/left/image_raw", dds::Qos::Default().KeepLast(2)),
        right(participant, "camera/right/image_raw", dds::Qos::Default().KeepLast(2)),
        left_info(participant, "camera/left/camera_info", dds::Qos::Default().KeepLast(2)),
        right_info(participant, "camera/right/camera_info", dds::Qos::Default().KeepLast(2)),
        pose(participant, "camera/pose", dds::Qos::Latched()),
        measurements(participant, "recognizer/measurement", dds::Qos::Default().KeepLast(10)),
        clouds(participant, "recognizer/points", dds::Qos::Default().KeepLast(2)) {
    EXPECT_TRUE(left.WaitForMatched(1, 5s));
    EXPECT_TRUE(pose.WaitForMatched(1, 5s));
    EXPECT_TRUE(measurements.WaitForMatched(1, 5s));
    thread = std::thread([this] {
      try {
        node->Run();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "recognizer failed: " << e.what();
      }
    });
  }
  ~Rig() {
    node->Stop();
    thread.join();
  }
  std::uint64_t Count(const std::string& counter) { return node->status().Counter(counter).load(); }
  bool WaitCount(const std::string& counter, std::uint64_t n, std::chrono::milliseconds timeout = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (Count(counter) < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
  /// Sends a frame stamped `sec`; parts can be left out or replaced.
  void Send(std::int32_t sec, Frame f, bool send_left = true, bool send_right = true, bool send_info = true,
            std::int32_t pose_offset_s = 0) {
    builtin_interfaces::msg::Time stamp;
    stamp.sec(sec);
    for (auto* h :
         {&f.left.header(), &f.right.header(), &f.left_info.header(), &f.right_info.header(), &f.pose.header()})
      h->stamp(stamp);
    f.pose.header().stamp().sec(sec + pose_offset_s);
    if (send_left) left.Write(f.left);
    if (send_info) left_info.Write(f.left_info);
    if (send_right) right.Write(f.right);
    if (send_info) right_info.Write(f.right_info);
    pose.Write(f.pose);
  }

  dds::Participant participant;
  YAML::Node root;
  component::Context context;
  std::unique_ptr<RecognizerNode> node;
  dds::Writer<Image> left, right;
  dds::Writer<CameraInfo> left_info, right_info;
  dds::Writer<PoseStamped> pose;
  dds::Reader<Measurement> measurements;
  dds::Reader<PointCloud2> clouds;
  std::thread thread;
};

TEST(RecognizerNode, StereoPairInMeasurementAndCloudOut) {
  Rig rig(190);
  rig.Send(100, KitchenFrame());
  const auto m = rig.measurements.WaitTakeOne(60s);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->sequence_number(), 1u);
  EXPECT_EQ(m->viewpoint_id(), 6u);  // recovered from the commanded pose
  EXPECT_EQ(m->header().stamp().sec(), 100);
  EXPECT_EQ(m->header().frame_id(), "world");
  EXPECT_NEAR(m->camera_pose().position().x(), KitchenFrame().pose.pose().position().x(), 1e-12);
  EXPECT_GE(m->detections().size(), 4u);
  for (std::size_t i = 0; i < m->detections().size(); ++i)
    EXPECT_NO_THROW(convert::FromDetectionMsg(m->detections()[i], "detections[" + std::to_string(i) + "]"));
  const auto cloud = rig.clouds.WaitTakeOne(20s);
  ASSERT_TRUE(cloud.has_value());
  EXPECT_EQ(cloud->header().frame_id(), "world");
  ASSERT_EQ(cloud->fields().size(), 3u);
  EXPECT_EQ(cloud->fields()[2].name(), "z");
  EXPECT_EQ(cloud->fields()[2].offset(), 8u);
  EXPECT_GT(cloud->width(), 500u);
  EXPECT_EQ(cloud->data().size(), 12u * cloud->width());
}

TEST(RecognizerNode, BadFramesAreSkippedCountedAndTheNodeCarriesOn) {
  Rig rig(191);
  Frame f = KitchenFrame();
  f.left.width(320);  // size disagrees with camera_info
  rig.Send(1, f);
  ASSERT_TRUE(rig.WaitCount("rejected.size_mismatch", 1));
  f = KitchenFrame();
  f.right.encoding("yuv422");
  rig.Send(2, f);
  ASSERT_TRUE(rig.WaitCount("rejected.bad_encoding", 1));
  f = KitchenFrame();
  f.left.data().clear();
  rig.Send(3, f);
  ASSERT_TRUE(rig.WaitCount("rejected.empty", 1));
  f = KitchenFrame();
  f.left.data().resize(1000);  // too few bytes for its size
  rig.Send(4, f);
  ASSERT_TRUE(rig.WaitCount("rejected.size_mismatch", 2));
  rig.Send(5, KitchenFrame(), true, false);  // a left image that never pairs up
  ASSERT_TRUE(rig.WaitCount("rejected.unpaired", 1));
  f = KitchenFrame();
  f.pose.pose().orientation().w(std::nan(""));
  rig.Send(6, f);
  ASSERT_TRUE(rig.WaitCount("rejected.bad_pose", 1));
  ASSERT_TRUE(rig.WaitCount("rejected.missing_pose", 1));  // its pair then has no pose
  EXPECT_EQ(rig.Count("measurements"), 0u);
  rig.Send(7, KitchenFrame());  // and a good frame still gets through
  const auto m = rig.measurements.WaitTakeOne(60s);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->header().stamp().sec(), 7);
  EXPECT_EQ(m->sequence_number(), 1u);
  // A pair whose pose is a second away (beyond pose_tolerance_s) is not measured: counted.
  rig.Send(8, KitchenFrame(), true, true, true, /*pose_offset_s=*/1);
  ASSERT_TRUE(rig.WaitCount("rejected.missing_pose", 2));
  EXPECT_EQ(rig.Count("measurements"), 1u);
}

TEST(RecognizerNode, FramesWithoutCameraInfoAreSkipped) {
  Rig rig(192);
  rig.Send(1, KitchenFrame(), true, true, false);
  ASSERT_TRUE(rig.WaitCount("rejected.missing_camera_info", 1));
  EXPECT_EQ(rig.Count("measurements"), 0u);
  rig.Send(2, KitchenFrame());
  EXPECT_TRUE(rig.measurements.WaitTakeOne(60s).has_value());
}

}  // namespace
}  // namespace nextview::recognizer
