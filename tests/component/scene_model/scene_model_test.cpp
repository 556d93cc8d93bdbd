// The scene_model node over real DDS domains kDomainBase + 0..3 (224-227), 229 and 132: a scripted measurement
// sequence, bad input, the OctoMap from a cloud, the visualization topics, and a restart after SIGKILL (child process).
#include "components/scene_model/node.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "common/convert/msg_convert.hpp"
#include "components/scene_model/marker_msgs.hpp"
#include "dds_test_util.hpp"
#include "fixtures.hpp"
#include "process.hpp"

namespace nextview::scene_model {
namespace {

using namespace std::chrono_literals;
using nextview_msgs::msg::Measurement;
using nextview_msgs::msg::SceneModel;
using testing::ClassIdOf;
using testing::LookAt;
using testing::MakeDetection;

// The task assigned 250-259, but Fast DDS allows domain ids up to 232 only (port mapping):
// 224-227 here, one constant to move them.
constexpr int kDomainBase = 224;

const Eigen::Isometry3d kCamera = LookAt({0.8, 0.0, 0.5}, Eigen::Vector3d::Zero());

Measurement MakeMeasurement(std::uint64_t sequence, const Eigen::Isometry3d& X_world_camera,
                            const std::vector<estimation::Detection>& detections) {
  Measurement m;
  m.header().frame_id("world");
  m.header().stamp(convert::NowMsg());
  m.sequence_number(sequence);
  m.viewpoint_id(6);
  m.camera_pose(convert::ToPoseMsg(X_world_camera));
  for (const auto& d : detections) m.detections().push_back(convert::ToDetectionMsg(d, 50, 60));
  return m;
}

float ProbabilityOf(const nextview_msgs::msg::ObjectHypothesis& object, estimation::ClassId id) {
  for (const auto& c : object.classes())
    if (c.class_id() == id) return c.probability();
  return 0.0f;
}

/// The node in this process on its own participant, and a second participant for the test.
struct Rig {
  Rig(int domain, YAML::Node root)
      : node_participant(test::DomainConfig(domain), "scene_model_node"),
        participant(test::DomainConfig(domain), "scene_model_test"),
        root_(std::move(root)),
        context{node_participant, root_},
        node(std::make_unique<SceneModelNode>("scene_model", context)),
        measurements(participant, "recognizer/measurement", dds::Qos::Default().KeepLast(10)),
        objects(participant, "scene_model/objects", dds::Qos::Latched().KeepLast(10)) {
    EXPECT_TRUE(measurements.WaitForMatched(1, 10s));
    EXPECT_TRUE(objects.WaitForMatched(1, 10s));
    thread = std::thread([this] {
      try {
        node->Run();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "scene_model failed: " << e.what();
      }
    });
  }
  ~Rig() {
    node->Stop();
    thread.join();
  }
  /// The first SceneModel whose measurement_sequence is `sequence`.
  std::optional<SceneModel> WaitModel(std::uint64_t sequence, std::chrono::milliseconds timeout = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    SceneModel model;
    while (std::chrono::steady_clock::now() < deadline) {
      if (objects.WaitTakeOne(model, 100ms) && model.measurement_sequence() == sequence) return model;
    }
    return std::nullopt;
  }
  std::uint64_t Counter(const std::string& name) {
    const auto snapshot = node->status().Snapshot(1);
    for (const auto& c : snapshot.counters())
      if (c.name() == name) return c.value();
    return 0;
  }
  bool WaitCounter(const std::string& name, std::uint64_t n, std::chrono::milliseconds timeout = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (Counter(name) < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);  // polling a counter: there is no sample to wait on
    }
    return true;
  }

  dds::Participant node_participant;
  dds::Participant participant;
  YAML::Node root_;
  component::Context context;
  std::unique_ptr<SceneModelNode> node;
  dds::Writer<Measurement> measurements;
  dds::Reader<SceneModel> objects;
  std::thread thread;
};

TEST(SceneModelNode, ScriptedSequenceGivesInstancesClassesEntropiesAndResolvesLookAlikes) {
  Rig rig(kDomainBase + 0, YAML::Node());
  const auto green = ClassIdOf("soup_box_green"), blue = ClassIdOf("soup_box_blue"), salt = ClassIdOf("salt_box");
  const Eigen::Vector3d p_soup(0.0, 0.1, 0.08), p_salt(0.1, -0.15, 0.08);
  // The empty model is latched at start.
  const auto initial = rig.WaitModel(0);
  ASSERT_TRUE(initial);
  EXPECT_TRUE(initial->objects().empty());

  rig.measurements.Write(MakeMeasurement(1, kCamera,
                                         {MakeDetection({{green, 0.5}, {blue, 0.5}}, p_soup, {0, 0, 0.2}, 0.03, 0.2),
                                          MakeDetection({{salt, 1.0}}, p_salt, {0, 0, 1.0}, 0.03, 0.2)}));
  const auto first = rig.WaitModel(1);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->sequence_number(), 1u);
  ASSERT_EQ(first->objects().size(), 2u);
  EXPECT_NEAR(ProbabilityOf(first->objects()[0], green), 0.5, 0.02);
  EXPECT_NEAR(ProbabilityOf(first->objects()[1], salt), 1.0, 1e-3);
  EXPECT_FALSE(first->all_satisfied());

  const auto X_other = LookAt({0.0, 0.8, 0.5}, Eigen::Vector3d::Zero());
  rig.measurements.Write(MakeMeasurement(2, X_other,
                                         {MakeDetection({{green, 0.95}, {blue, 0.05}}, p_soup, {0, 0, 0.2}, 0.01, 0.05),
                                          MakeDetection({{salt, 1.0}}, p_salt, {0, 0, 1.0}, 0.01, 0.05)}));
  const auto second = rig.WaitModel(2);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->sequence_number(), 2u);
  ASSERT_EQ(second->objects().size(), 2u);
  EXPECT_GT(ProbabilityOf(second->objects()[0], green), 0.9);  // the look-alike resolved
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_LT(second->objects()[i].entropy_upper_bound(), first->objects()[i].entropy_upper_bound() - 3.0);
  EXPECT_NEAR(second->total_entropy(),
              second->objects()[0].entropy_upper_bound() + second->objects()[1].entropy_upper_bound(), 1e-9);
  EXPECT_TRUE(second->objects()[1].satisfied());
  EXPECT_EQ(rig.Counter("transitions"), 1u);
}

TEST(SceneModelNode, BadInputIsRejectedCountedAndLeavesTheModelUnchanged) {
  Rig rig(kDomainBase + 1, YAML::Node());
  const auto salt = ClassIdOf("salt_box");
  const auto good = MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  rig.measurements.Write(MakeMeasurement(1, kCamera, {good}));
  const auto before = rig.WaitModel(1);
  ASSERT_TRUE(before);

  auto msg = MakeMeasurement(2, kCamera, {good, good, good, good, good});
  msg.detections()[0].components()[0].mean()[2] = std::numeric_limits<double>::quiet_NaN();
  msg.detections()[1].components()[0].covariance()[0] = -1.0;
  msg.detections()[2].components()[0].class_id(999);
  msg.detections()[2].classes()[0].class_id(999);
  msg.detections()[3].classes()[0].probability(0.6f);
  msg.detections()[4].components()[0].weight(0.5);
  rig.measurements.Write(msg);
  const auto after = rig.WaitModel(2);
  ASSERT_TRUE(after);
  ASSERT_EQ(after->objects().size(), before->objects().size());
  EXPECT_EQ(after->objects()[0].components()[0].mean(), before->objects()[0].components()[0].mean());
  EXPECT_EQ(after->objects()[0].components()[0].covariance(), before->objects()[0].components()[0].covariance());
  EXPECT_EQ(after->objects()[0].observations(), 1u);
  EXPECT_EQ(rig.Counter("rejected.non_finite"), 1u);
  EXPECT_EQ(rig.Counter("rejected.not_positive_definite"), 1u);
  EXPECT_EQ(rig.Counter("rejected.unknown_class"), 1u);
  EXPECT_GE(rig.Counter("rejected.weights_not_normalized") + rig.Counter("rejected.incompatible"), 2u);
  EXPECT_NE(rig.node->status().last_error().find("measurement 2: detections["), std::string::npos)
      << rig.node->status().last_error();

  rig.measurements.Write(MakeMeasurement(2, kCamera, {good}));  // repeated sequence number
  rig.measurements.Write(MakeMeasurement(1, kCamera, {good}));  // old
  ASSERT_TRUE(rig.WaitCounter("rejected.old_sequence", 2));
  // The server runs on: the next good measurement is fused.
  rig.measurements.Write(MakeMeasurement(3, kCamera, {good}));
  const auto later = rig.WaitModel(3);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->sequence_number(), 3u);
  EXPECT_EQ(later->objects()[0].observations(), 2u);
}

TEST(SceneModelNode, MarkersStartWithDeleteAllAndShowEveryComponent) {
  SceneModelServer server{ServerConfig{}};
  const auto green = ClassIdOf("soup_box_green"), blue = ClassIdOf("soup_box_blue");
  Observation o;
  o.sequence = 1;
  o.X_world_camera = kCamera;
  o.detections = {MakeDetection({{green, 0.6}, {blue, 0.4}}, {0.0, 0.1, 0.08}, {0, 0, 0.2})};
  ASSERT_TRUE(server.Apply(o).applied);
  const std::size_t components = server.scene().objects[0].belief.components.size();
  ASSERT_EQ(components, 2u);
  const auto array = MakeMarkerArray(server.scene(), CatalogueGeometry(), "world", convert::NowMsg());
  ASSERT_EQ(array.markers().size(), 1 + 3 * components + 1 + 1);
  EXPECT_EQ(array.markers()[0].action(), visualization_msgs::msg::Marker_Constants::DELETEALL);
  std::map<std::string, int> by_namespace;
  for (const auto& m : array.markers()) ++by_namespace[m.ns()];
  EXPECT_EQ(by_namespace["translation_97"], 2);
  EXPECT_EQ(by_namespace["rotation_97"], 2);
  EXPECT_EQ(by_namespace["rotation_axis"], 2);
  EXPECT_EQ(by_namespace["label"], 1);
  EXPECT_EQ(by_namespace["shape"], 1);
  // Transparency by weight: the heavier component is the more opaque one.
  const auto& c = server.scene().objects[0].belief.components;
  EXPECT_EQ(c[0].weight > c[1].weight, array.markers()[1].color().a() > array.markers()[4].color().a());
  EXPECT_NE(array.markers()[1].color().a(), array.markers()[4].color().a());
  const auto& label = array.markers()[array.markers().size() - 2];
  EXPECT_NE(label.text().find("soup_box_green"), std::string::npos) << label.text();
  EXPECT_EQ(label.type(), visualization_msgs::msg::Marker_Constants::TEXT_VIEW_FACING);
}

/// The shape marker of a one-object scene of `class_name` at `X_world_object`.
visualization_msgs::msg::Marker ShapeMarkerOf(const std::string& class_name, const Eigen::Isometry3d& X_world_object) {
  estimation::Scene scene;
  estimation::ObjectHypothesis object;
  object.instance_id = 5;
  estimation::MixtureComponent component;
  component.class_id = ClassIdOf(class_name);
  component.gaussian.mean = estimation::PoseFromIsometry(X_world_object);
  component.gaussian.covariance = 1e-4 * estimation::Matrix6d::Identity();
  object.belief.components = {component};
  scene.objects = {object};
  const auto array = MakeMarkerArray(scene, CatalogueGeometry(), "lab", convert::NowMsg());
  for (const auto& m : array.markers())
    if (m.ns() == "shape") return m;
  ADD_FAILURE() << "no shape marker";
  return {};
}

TEST(SceneModelNode, ShapeMarkersAreCubesCylindersAndRevolvedMeshesAtTheObjectsPose) {
  using namespace visualization_msgs::msg::Marker_Constants;
  const Eigen::Isometry3d X = Eigen::Translation3d(0.1, -0.2, 0.07) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ());
  const auto box = ShapeMarkerOf("salt_box", X);
  EXPECT_EQ(box.type(), CUBE);
  EXPECT_EQ(box.id(), 5);
  EXPECT_EQ(box.header().frame_id(), "lab");
  EXPECT_NEAR(box.scale().x(), 0.09, 1e-12);
  EXPECT_NEAR(box.scale().y(), 0.05, 1e-12);
  EXPECT_NEAR(box.scale().z(), 0.14, 1e-12);
  EXPECT_LT((convert::FromPoseMsg(box.pose()).matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_FLOAT_EQ(box.color().a(), 1.0f);  // one class, probability 1
  EXPECT_TRUE(box.points().empty());
  const auto can = ShapeMarkerOf("soup_can_tomato", X);
  EXPECT_EQ(can.type(), CYLINDER);
  EXPECT_NEAR(can.scale().x(), 0.075, 1e-12);
  EXPECT_NEAR(can.scale().z(), 0.105, 1e-12);
  const auto bottle = ShapeMarkerOf("wine_bottle", X);
  EXPECT_EQ(bottle.type(), TRIANGLE_LIST);
  EXPECT_EQ(bottle.scale().x(), 1.0);
  EXPECT_EQ(bottle.points().size(), 3u * 240u);
  EXPECT_LT((convert::FromPoseMsg(bottle.pose()).matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NE(bottle.color().r() + bottle.color().g() + bottle.color().b(),
            box.color().r() + box.color().g() + box.color().b());  // colours by class
}

sensor_msgs::msg::PointCloud2 MakeCloud(const std::vector<Eigen::Vector3f>& points) {
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header().frame_id("world");
  cloud.height(1);
  cloud.width(static_cast<std::uint32_t>(points.size()));
  for (const auto& [name, offset] : {std::pair{"x", 0u}, {"y", 4u}, {"z", 8u}}) {
    sensor_msgs::msg::PointField f;
    f.name(name);
    f.offset(offset);
    f.datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
    f.count(1);
    cloud.fields().push_back(f);
  }
  cloud.point_step(12);
  cloud.row_step(12 * cloud.width());
  cloud.data().resize(points.size() * 12);
  for (std::size_t i = 0; i < points.size(); ++i) std::memcpy(&cloud.data()[i * 12], points[i].data(), 12);
  cloud.is_dense(true);
  return cloud;
}

/// The first map with data on `octomap` (the latched map of the empty tree comes first),
/// with its tree.
struct ReceivedMap {
  octomap_msgs::msg::Octomap msg;
  std::unique_ptr<octomap::OcTree> tree;
  /// 'u' unknown, 'o' occupied, 'f' free.
  char State(double x, double y, double z) const {
    const auto* n = tree->search(x, y, z);
    return n == nullptr ? 'u' : tree->isNodeOccupied(n) ? 'o' : 'f';
  }
};
std::optional<ReceivedMap> FirstMapWithData(dds::Reader<octomap_msgs::msg::Octomap>& octomap) {
  ReceivedMap map;
  while (octomap.WaitTakeOne(map.msg, 10s)) {
    if (map.msg.data().empty()) continue;
    map.tree = std::make_unique<octomap::OcTree>(map.msg.resolution());
    std::stringstream bytes(std::string(map.msg.data().begin(), map.msg.data().end()));
    map.tree->readBinaryData(bytes);
    return map;
  }
  return std::nullopt;
}

/// The endpoints that feed the node clouds and camera poses and read its map.
struct CloudPeers {
  explicit CloudPeers(dds::Participant& participant)
      : pose(participant, "camera/pose", dds::Qos::Latched().KeepLast(4)),
        points(participant, "recognizer/points", dds::Qos::Default().KeepLast(2)),
        octomap(participant, "scene_model/octomap", dds::Qos::Latched().KeepLast(4)) {}
  dds::Writer<geometry_msgs::msg::PoseStamped> pose;
  dds::Writer<sensor_msgs::msg::PointCloud2> points;
  dds::Reader<octomap_msgs::msg::Octomap> octomap;
};

TEST(SceneModelNode, CloudOfABoxGivesAnOctomapFreeInFrontUnknownBehind) {
  Rig rig(kDomainBase + 2, YAML::Node());
  CloudPeers peers(rig.participant);
  ASSERT_TRUE(peers.points.WaitForMatched(1, 10s));
  ASSERT_TRUE(peers.pose.WaitForMatched(1, 10s));
  auto& [pose, points, octomap] = peers;
  geometry_msgs::msg::PoseStamped camera;
  camera.header().frame_id("world");
  camera.pose(convert::ToPoseMsg(LookAt({-0.55, 0.0, 0.05}, {0.0, 0.0, 0.05})));
  pose.Write(camera);
  ASSERT_TRUE(rig.WaitCounter("camera_poses", 1));
  // A malformed cloud first: rejected and counted, the node runs on.
  auto bad = MakeCloud({{0, 0, 0}});
  bad.fields()[0].datatype(sensor_msgs::msg::PointField_Constants::FLOAT64);
  points.Write(bad);
  ASSERT_TRUE(rig.WaitCounter("rejected.invalid_argument", 1));
  points.Write(MakeCloud(testing::BoxFrontFace({0.0, -0.1, 0.0}, {0.1, 0.1, 0.2}, 0.004)));
  ASSERT_TRUE(rig.WaitCounter("clouds", 1));
  const auto received = FirstMapWithData(octomap);
  ASSERT_TRUE(received);
  EXPECT_TRUE(received->msg.binary());
  EXPECT_EQ(received->msg.id(), "OcTree");
  EXPECT_DOUBLE_EQ(received->msg.resolution(), ServerConfig{}.octomap_resolution_m);
  EXPECT_EQ(received->State(-0.3, 0.0, 0.05), 'f');
  EXPECT_EQ(received->State(0.003, 0.0, 0.1), 'o');
  EXPECT_EQ(received->State(0.3, 0.0, 0.1), 'u');
}

/// A message on `reader` that `pred` accepts, within `timeout`.
template <class T, class Pred>
std::optional<T> WaitFor(dds::Reader<T>& reader, Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  T msg;
  while (std::chrono::steady_clock::now() < deadline)
    if (reader.WaitTakeOne(msg, 100ms) && pred(msg)) return msg;
  return std::nullopt;
}

// The visualization topics of a real node, each in the world's frame: the objects' frames on
// /tf, their shapes among the markers, the OctoMap as voxels. Domain 132: the assigned 232-239
// minus 100 (Fast DDS computes ports only for ids up to 232).
TEST(SceneModelNode, PublishesObjectFramesShapesAndOctomapVoxelsInTheWorldFrame) {
  using visualization_msgs::msg::MarkerArray;
  namespace marker = visualization_msgs::msg::Marker_Constants;
  YAML::Node root;
  root["world"]["frame"] = "lab";
  Rig rig(132, root);
  dds::Reader<tf2_msgs::msg::TFMessage> tf(rig.participant, "tf", dds::Qos::Default().KeepLast(100));
  dds::Reader<MarkerArray> markers(rig.participant, "scene_model/markers", dds::Qos::Default().KeepLast(1));
  dds::Reader<MarkerArray> voxels(rig.participant, "scene_model/octomap_markers", dds::Qos::Latched());
  CloudPeers peers(rig.participant);
  ASSERT_TRUE(tf.WaitForMatched(1, 10s));
  ASSERT_TRUE(markers.WaitForMatched(1, 10s));
  ASSERT_TRUE(peers.points.WaitForMatched(1, 10s));
  // At start the map is empty: the whole workspace (1.2 x 0.8 x 0.3 m) unknown, in 2 cm cubes.
  const auto empty = WaitFor(voxels, [](const MarkerArray&) { return true; });
  ASSERT_TRUE(empty);
  ASSERT_EQ(empty->markers().size(), 3u);
  EXPECT_EQ(empty->markers()[0].action(), marker::DELETEALL);
  EXPECT_EQ(empty->markers()[1].ns(), "occupied");
  EXPECT_EQ(empty->markers()[2].ns(), "unknown");
  for (const auto& m : empty->markers()) EXPECT_EQ(m.header().frame_id(), "lab");
  EXPECT_EQ(empty->markers()[2].type(), marker::CUBE_LIST);
  EXPECT_DOUBLE_EQ(empty->markers()[2].scale().x(), 0.02);
  EXPECT_TRUE(empty->markers()[1].points().empty());
  EXPECT_EQ(empty->markers()[2].points().size(), 60u * 40u * 15u);

  const Eigen::Vector3d p_salt(0.1, -0.15, 0.07);
  rig.measurements.Write(
      MakeMeasurement(1, kCamera, {MakeDetection({{ClassIdOf("salt_box"), 1.0}}, p_salt, {0, 0, 1.0})}));
  const auto model = rig.WaitModel(1);
  ASSERT_TRUE(model);
  ASSERT_EQ(model->objects().size(), 1u);
  const auto frames = WaitFor(tf, [](const tf2_msgs::msg::TFMessage& m) { return !m.transforms().empty(); });
  ASSERT_TRUE(frames);
  ASSERT_EQ(frames->transforms().size(), 1u);
  const auto& transform = frames->transforms()[0];
  EXPECT_EQ(transform.header().frame_id(), "lab");
  EXPECT_EQ(transform.child_frame_id(), "object_" + std::to_string(model->objects()[0].instance_id()));
  EXPECT_EQ(transform.header().stamp(), model->header().stamp());
  const auto& mean = model->objects()[0].components()[0].mean();
  EXPECT_NEAR(transform.transform().translation().x(), mean[0], 1e-9);
  EXPECT_NEAR(transform.transform().translation().y(), mean[1], 1e-9);
  EXPECT_NEAR(transform.transform().translation().z(), mean[2], 1e-9);
  const auto shapes = WaitFor(markers, [](const MarkerArray& a) {
    return std::any_of(a.markers().begin(), a.markers().end(), [](const auto& m) { return m.ns() == "shape"; });
  });
  ASSERT_TRUE(shapes);
  for (const auto& m : shapes->markers()) EXPECT_EQ(m.header().frame_id(), "lab") << m.ns();

  // A cloud: the map changes, its occupied voxels follow (within the 1 s period).
  geometry_msgs::msg::PoseStamped camera;
  camera.header().frame_id("lab");
  camera.pose(convert::ToPoseMsg(LookAt({-0.55, 0.0, 0.05}, {0.0, 0.0, 0.05})));
  peers.pose.Write(camera);
  ASSERT_TRUE(rig.WaitCounter("camera_poses", 1));
  auto cloud = MakeCloud(testing::BoxFrontFace({0.0, -0.1, 0.0}, {0.1, 0.1, 0.2}, 0.004));
  cloud.header().frame_id("lab");
  peers.points.Write(cloud);
  const auto mapped = WaitFor(
      voxels, [](const MarkerArray& a) { return !a.markers()[1].points().empty(); }, 5s);
  ASSERT_TRUE(mapped);
  EXPECT_LT(mapped->markers()[2].points().size(), 60u * 40u * 15u);
}

// The camera moves on before a view's cloud arrives (the planner commands the next view as
// soon as the measurement is fused): the cloud's rays must still start where its images were
// taken, and the map is stamped with the cloud's stamp so the planner knows what it holds.
TEST(SceneModelNode, CloudRaysStartAtThePoseOfTheirOwnStamp) {
  Rig rig(229, YAML::Node());  // 229: outside the base range, free (README's domain list)
  CloudPeers peers(rig.participant);
  ASSERT_TRUE(peers.points.WaitForMatched(1, 10s));
  ASSERT_TRUE(peers.pose.WaitForMatched(1, 10s));
  auto& [pose, points, octomap] = peers;
  geometry_msgs::msg::PoseStamped first, second;
  first.header().frame_id("world");
  first.header().stamp().sec(100);
  first.header().stamp().nanosec(5);
  first.pose(convert::ToPoseMsg(LookAt({-0.55, 0.0, 0.05}, {0.0, 0.0, 0.05})));
  second = first;
  second.header().stamp().sec(101);
  second.pose(convert::ToPoseMsg(LookAt({0.55, 0.0, 0.05}, {0.0, 0.0, 0.05})));  // the far side
  pose.Write(first);
  pose.Write(second);
  ASSERT_TRUE(rig.WaitCounter("camera_poses", 2));
  auto cloud = MakeCloud(testing::BoxFrontFace({0.0, -0.1, 0.0}, {0.1, 0.1, 0.2}, 0.004));  // seen from -x
  cloud.header().stamp(first.header().stamp());
  points.Write(cloud);
  ASSERT_TRUE(rig.WaitCounter("clouds", 1));
  EXPECT_EQ(rig.Counter("clouds_without_their_pose"), 0u);
  const auto received = FirstMapWithData(octomap);
  ASSERT_TRUE(received);
  EXPECT_EQ(received->msg.header().stamp().sec(), 100);
  EXPECT_EQ(received->msg.header().stamp().nanosec(), 5u);
  EXPECT_EQ(received->State(-0.3, 0.0, 0.05), 'f');  // between the first pose and the face
  EXPECT_EQ(received->State(0.3, 0.0, 0.1), 'u');    // from the second pose this would have been carved free
}

TEST(SceneModelNode, RestartAfterSigkillPublishesTheSameModel) {
  const auto dir = std::filesystem::temp_directory_path() / ("scene_model_restart_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto config_file = dir / "config.yaml";
  {
    std::ofstream out(config_file);
    out << "dds:\n  domain_id: " << kDomainBase + 3
        << "\n  profiles_file: \"\"\nscene_model:\n  snapshot_file: " << (dir / "model.txt").string() << "\n";
  }
  dds::Participant participant(test::DomainConfig(kDomainBase + 3), "scene_model_restart_test");
  dds::Writer<Measurement> measurements(participant, "recognizer/measurement", dds::Qos::Default().KeepLast(10));
  const auto green = ClassIdOf("soup_box_green"), blue = ClassIdOf("soup_box_blue"), salt = ClassIdOf("salt_box");
  auto wait_model = [&](dds::Reader<SceneModel>& reader, std::uint64_t sequence,
                        std::chrono::milliseconds within = 15s) -> std::optional<SceneModel> {
    const auto deadline = std::chrono::steady_clock::now() + within;
    SceneModel model;
    while (std::chrono::steady_clock::now() < deadline)
      if (reader.WaitTakeOne(model, 100ms) && model.measurement_sequence() == sequence) return model;
    return std::nullopt;
  };

  std::optional<SceneModel> before;
  {
    test::Process server({SCENE_MODEL_RUNNER, config_file.string()});
    dds::Reader<SceneModel> objects(participant, "scene_model/objects", dds::Qos::Latched().KeepLast(10));
    ASSERT_TRUE(measurements.WaitForMatched(1, 15s));
    const std::vector<std::vector<estimation::Detection>> script = {
        {MakeDetection({{green, 0.5}, {blue, 0.5}}, {0.0, 0.1, 0.08}, {0, 0, 0.2}, 0.03, 0.2)},
        {MakeDetection({{green, 0.8}, {blue, 0.2}}, {0.002, 0.1, 0.08}, {0, 0, 0.21}, 0.02, 0.1),
         MakeDetection({{salt, 1.0}}, {0.1, -0.15, 0.08}, {0, 0, 1.0})},
        {MakeDetection({{salt, 1.0}}, {0.101, -0.15, 0.08}, {0, 0, 1.01})}};
    const Eigen::Isometry3d cameras[3] = {kCamera, LookAt({0.0, 0.8, 0.5}, Eigen::Vector3d::Zero()),
                                          LookAt({-0.8, 0.0, 0.5}, Eigen::Vector3d::Zero())};
    for (std::uint64_t s = 1; s <= 3; ++s) {
      measurements.Write(MakeMeasurement(s, cameras[s - 1], script[s - 1]));
      before = wait_model(objects, s);
      ASSERT_TRUE(before) << "no model for measurement " << s << "; server stderr:\n" << server.Stderr();
    }
    server.Signal(SIGKILL);
    ASSERT_TRUE(server.Wait(5s));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "model.txt.tmp"));
  ASSERT_TRUE(std::filesystem::exists(dir / "model.txt"));

  test::Process server({SCENE_MODEL_RUNNER, config_file.string()});
  dds::Reader<SceneModel> objects(participant, "scene_model/objects", dds::Qos::Latched().KeepLast(10));
  const auto after = wait_model(objects, 3);
  ASSERT_TRUE(after) << server.Stderr();
  EXPECT_EQ(after->sequence_number(), before->sequence_number());
  ASSERT_EQ(after->objects().size(), before->objects().size());
  for (std::size_t i = 0; i < after->objects().size(); ++i) {
    const auto& a = after->objects()[i];
    const auto& b = before->objects()[i];
    EXPECT_EQ(a.instance_id(), b.instance_id());
    EXPECT_EQ(a.observations(), b.observations());
    EXPECT_EQ(a.entropy_upper_bound(), b.entropy_upper_bound());
    ASSERT_EQ(a.components().size(), b.components().size());
    for (std::size_t k = 0; k < a.components().size(); ++k) {
      EXPECT_EQ(a.components()[k].class_id(), b.components()[k].class_id());
      EXPECT_EQ(a.components()[k].weight(), b.components()[k].weight());
      EXPECT_EQ(a.components()[k].mean(), b.components()[k].mean());
      EXPECT_EQ(a.components()[k].covariance(), b.components()[k].covariance());
    }
  }
  EXPECT_EQ(after->total_entropy(), before->total_entropy());
  // It carries on from there: a repeated measurement is old, a new one is fused. Written
  // again until fused: the new server's measurement reader may match our writer after its
  // model reached us (under load it did, and the volatile samples were lost), and each
  // repeat is old to it.
  std::optional<SceneModel> next;
  for (int attempt = 0; attempt < 15 && !next; ++attempt) {
    measurements.Write(MakeMeasurement(3, kCamera, {}));
    measurements.Write(MakeMeasurement(4, kCamera, {MakeDetection({{salt, 1.0}}, {0.1, -0.15, 0.08}, {0, 0, 1.0})}));
    next = wait_model(objects, 4, 1s);
  }
  ASSERT_TRUE(next) << server.Stderr();
  EXPECT_EQ(next->sequence_number(), 4u);
  server.Signal(SIGINT);
  EXPECT_EQ(server.Wait(10s), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace nextview::scene_model
