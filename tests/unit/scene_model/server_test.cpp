// The scene-model server's core without DDS: fusion, rejections, transition, negative
// information, snapshots, the OctoMap, cloud parsing and marker geometry.
#include "components/scene_model/server.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/estimation/entropy.hpp"
#include "common/estimation/errors.hpp"
#include "components/scene_model/markers.hpp"
#include "fixtures.hpp"

namespace nextview::scene_model {
namespace {

using estimation::ClassHistogram;
using estimation::ClassId;
using testing::ClassIdOf;
using testing::LookAt;
using testing::MakeDetection;

const Eigen::Vector3d kEye(0.8, 0.0, 0.5);
/// Rotation vector of an upright object facing the world axes.
const Eigen::Vector3d kUpright = Eigen::Vector3d::Zero();

Observation At(std::uint64_t sequence, const Eigen::Isometry3d& X_world_camera,
               std::vector<estimation::Detection> detections) {
  Observation o;
  o.sequence = sequence;
  o.X_world_camera = X_world_camera;
  o.detections = std::move(detections);
  return o;
}

Eigen::Isometry3d Camera() { return LookAt(kEye, Eigen::Vector3d::Zero()); }

double ProbabilityOf(const estimation::ObjectHypothesis& object, ClassId id) {
  for (const auto& h : ClassHistogram(object.belief))
    if (h.class_id == id) return h.probability;
  return 0.0;
}

TEST(SceneModelServer, ScriptedMeasurementsGiveInstancesClassesAndFallingEntropy) {
  SceneModelServer server{ServerConfig{}};
  const ClassId salt = ClassIdOf("salt_box"), ham = ClassIdOf("ham_tin");
  const Eigen::Vector3d p_salt(0.1, 0.1, 0.08), p_ham(-0.1, -0.15, 0.05);
  auto detections = [&] {
    return std::vector{MakeDetection({{salt, 1.0}}, p_salt, {0, 0, 0.3}, 0.03, 0.2),
                       MakeDetection({{ham, 1.0}}, p_ham, {0, 0, -0.5}, 0.03, 0.2)};
  };
  const ApplyResult first = server.Apply(At(1, Camera(), detections()));
  ASSERT_TRUE(first.applied);
  EXPECT_TRUE(first.rejections.empty());
  ASSERT_EQ(server.scene().objects.size(), 2u);
  const double h1 = estimation::TotalEntropyUpperBound(server.scene().objects);

  const ApplyResult second = server.Apply(At(2, Camera(), detections()));
  ASSERT_TRUE(second.applied);
  ASSERT_EQ(server.scene().objects.size(), 2u);  // associated, not duplicated
  EXPECT_FALSE(second.transition_applied);       // the camera did not move
  const double h2 = estimation::TotalEntropyUpperBound(server.scene().objects);
  // Two equal Gaussians fused: variance halves per dimension, -3 ln 2 per object.
  EXPECT_NEAR(h2 - h1, -2 * 3 * std::log(2.0), 0.05);
  EXPECT_NEAR(ProbabilityOf(server.scene().objects[0], salt), 1.0, 1e-6);
  EXPECT_NEAR(ProbabilityOf(server.scene().objects[1], ham), 1.0, 1e-6);
  EXPECT_EQ(server.scene().objects[0].observations, 2u);
  EXPECT_EQ(server.state().model_sequence, 2u);
  EXPECT_EQ(server.state().measurement_sequence, 2u);
}

TEST(SceneModelServer, LookAlikeAmbiguityResolvesOnADiscriminatingMeasurement) {
  SceneModelServer server{ServerConfig{}};
  const ClassId green = ClassIdOf("soup_box_green"), blue = ClassIdOf("soup_box_blue");
  const Eigen::Vector3d p(0.0, 0.1, 0.08);
  ASSERT_TRUE(server.Apply(At(1, Camera(), {MakeDetection({{green, 0.5}, {blue, 0.5}}, p, {0, 0, 0.2})})).applied);
  ASSERT_EQ(server.scene().objects.size(), 1u);
  EXPECT_NEAR(ProbabilityOf(server.scene().objects[0], green), 0.5, 0.02);
  ASSERT_TRUE(server.Apply(At(2, Camera(), {MakeDetection({{green, 0.95}, {blue, 0.05}}, p, {0, 0, 0.2})})).applied);
  ASSERT_EQ(server.scene().objects.size(), 1u);
  EXPECT_GT(ProbabilityOf(server.scene().objects[0], green), 0.9);
}

TEST(SceneModelServer, RejectsEachBadDetectionAloneAndFusesTheRest) {
  SceneModelServer server{ServerConfig{}};
  const ClassId salt = ClassIdOf("salt_box");
  ASSERT_TRUE(server.Apply(At(1, Camera(), {MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3})})).applied);
  const ServerState before = server.state();

  auto nan = MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  nan.likelihood.components[0].gaussian.mean[1] = std::numeric_limits<double>::quiet_NaN();
  auto not_pd = MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  not_pd.likelihood.components[0].gaussian.covariance(2, 2) = -1e-4;
  auto unknown = MakeDetection({{999, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  auto not_normalised = MakeDetection({{salt, 0.7}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  const ApplyResult result = server.Apply(At(2, Camera(), {nan, not_pd, unknown, not_normalised}));
  ASSERT_TRUE(result.applied);  // the message itself is fine: only its detections are bad
  ASSERT_EQ(result.rejections.size(), 4u);
  EXPECT_EQ(result.rejections[0].kind, "non_finite");
  EXPECT_EQ(result.rejections[1].kind, "not_positive_definite");
  EXPECT_EQ(result.rejections[2].kind, "unknown_class");
  EXPECT_EQ(result.rejections[3].kind, "weights_not_normalized");
  EXPECT_NE(result.rejections[2].message.find("detections[2]"), std::string::npos) << result.rejections[2].message;
  EXPECT_NE(result.rejections[2].message.find("999"), std::string::npos);
  // Nothing was fused: the objects are bit for bit those before.
  ServerState after = server.state();
  after.model_sequence = before.model_sequence;
  after.measurement_sequence = before.measurement_sequence;
  EXPECT_TRUE(after == before);

  // A good detection next to a bad one is fused.
  const ApplyResult mixed =
      server.Apply(At(3, Camera(), {unknown, MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3})}));
  EXPECT_EQ(mixed.rejections.size(), 1u);
  EXPECT_EQ(server.scene().objects[0].observations, 2u);
}

TEST(SceneModelServer, RejectsAnOldOrRepeatedSequenceNumberWhole) {
  SceneModelServer server{ServerConfig{}};
  const ClassId salt = ClassIdOf("salt_box");
  ASSERT_TRUE(server.Apply(At(5, Camera(), {MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3})})).applied);
  const ServerState before = server.state();
  for (const std::uint64_t old : {5u, 4u, 0u}) {
    const ApplyResult r =
        server.Apply(At(old, Camera(), {MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3})}));
    EXPECT_FALSE(r.applied);
    ASSERT_EQ(r.rejections.size(), 1u);
    EXPECT_EQ(r.rejections[0].kind, "old_sequence");
    EXPECT_TRUE(server.state() == before);
  }
}

TEST(SceneModelServer, RejectsANonFiniteCameraPoseWhole) {
  SceneModelServer server{ServerConfig{}};
  Eigen::Isometry3d X = Camera();
  X.translation().x() = std::numeric_limits<double>::infinity();
  const ApplyResult r = server.Apply(At(1, X, {}));
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(server.state().model_sequence, 0u);
}

TEST(SceneModelServer, AppliesTheTransitionOnlyWhenTheCameraMoved) {
  SceneModelServer server{ServerConfig{}};
  const ClassId salt = ClassIdOf("salt_box");
  ASSERT_TRUE(server.Apply(At(1, Camera(), {MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3})})).applied);
  const double xx = server.scene().objects[0].belief.components[0].gaussian.covariance(0, 0);
  EXPECT_FALSE(server.Apply(At(2, Camera(), {})).transition_applied);
  EXPECT_EQ(server.scene().objects[0].belief.components[0].gaussian.covariance(0, 0), xx);
  const ApplyResult moved = server.Apply(At(3, LookAt({0.0, 0.8, 0.5}, Eigen::Vector3d::Zero()), {}));
  EXPECT_TRUE(moved.transition_applied);
  // Eq. 14: sigma_xy^2 added in x.
  EXPECT_NEAR(server.scene().objects[0].belief.components[0].gaussian.covariance(0, 0), xx + 0.0168 * 0.0168, 1e-9);
}

ServerConfig NegativeInformation() {
  ServerConfig config;
  config.negative_information = true;
  return config;
}

TEST(SceneModelServer, NegativeInformationRemovesAVisibleInstanceThatIsNeverSeenAgain) {
  SceneModelServer server{NegativeInformation()};
  const ClassId salt = ClassIdOf("salt_box"), ham = ClassIdOf("ham_tin");
  const auto real = MakeDetection({{salt, 1.0}}, {0.1, 0.1, 0.08}, {0, 0, 0.3});
  const ApplyResult first =
      server.Apply(At(1, Camera(), {real, MakeDetection({{ham, 1.0}}, {-0.1, -0.2, 0.05}, kUpright)}));
  ASSERT_TRUE(first.applied);
  for (const auto& r : first.rejections) ADD_FAILURE() << r.kind << ": " << r.message;
  ASSERT_EQ(server.scene().objects.size(), 2u);
  const auto ham_id = server.scene().objects[1].instance_id;
  EXPECT_TRUE(server.ShouldBeVisible(server.scene().objects[1], Camera()));
  std::vector<estimation::InstanceId> removed;
  for (std::uint64_t s = 2; s <= 6 && removed.empty(); ++s) removed = server.Apply(At(s, Camera(), {real})).removed;
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0], ham_id);
  ASSERT_EQ(server.scene().objects.size(), 1u);
  EXPECT_EQ(server.state().existence.count(ham_id), 0u);
  EXPECT_GT(server.state().existence.at(server.scene().objects[0].instance_id), 0.9);
}

TEST(SceneModelServer, NegativeInformationSparesOccludedAndOutOfViewInstances) {
  SceneModelServer server{NegativeInformation()};
  const ClassId salt = ClassIdOf("salt_box"), tea = ClassIdOf("tea_green");
  // The tea box stands right behind the salt box as the camera (on +x) sees it.
  const auto front = MakeDetection({{salt, 1.0}}, {0.15, 0.0, 0.08}, kUpright);
  ASSERT_TRUE(
      server.Apply(At(1, Camera(), {front, MakeDetection({{tea, 1.0}}, {-0.05, 0.0, 0.06}, kUpright)})).applied);
  ASSERT_EQ(server.scene().objects.size(), 2u);
  EXPECT_FALSE(server.ShouldBeVisible(server.scene().objects[1], Camera()));
  // Looking away: nothing is in the frustum.
  const auto away = LookAt(kEye, kEye + Eigen::Vector3d(1, 0, 0));
  for (std::uint64_t s = 2; s <= 8; ++s) {
    const ApplyResult r = server.Apply(At(s, s % 2 ? away : Camera(), {front}));
    ASSERT_TRUE(r.applied);
    EXPECT_TRUE(r.removed.empty()) << "at " << s;
  }
  EXPECT_EQ(server.scene().objects.size(), 2u);
}

TEST(SceneModelServer, WithoutNegativeInformationUndetectedInstancesStay) {
  SceneModelServer server{ServerConfig{}};
  ASSERT_TRUE(
      server.Apply(At(1, Camera(), {MakeDetection({{ClassIdOf("ham_tin"), 1.0}}, {-0.1, -0.2, 0.05}, kUpright)}))
          .applied);
  for (std::uint64_t s = 2; s <= 8; ++s) EXPECT_TRUE(server.Apply(At(s, Camera(), {})).removed.empty());
  EXPECT_EQ(server.scene().objects.size(), 1u);
}

ServerState SomeState() {
  SceneModelServer server{ServerConfig{}};
  const ClassId green = ClassIdOf("soup_box_green"), blue = ClassIdOf("soup_box_blue");
  server.Apply(At(1, Camera(),
                  {MakeDetection({{green, 0.5}, {blue, 0.5}}, {0.0, 0.1, 0.08}, {0.1, 2.9, 0.3}),
                   MakeDetection({{ClassIdOf("ham_tin"), 1.0}}, {-0.1, -0.2, 0.05}, {0, 0, 1.0 / 3})}));
  server.Apply(At(2, LookAt({0.0, 0.8, 0.5}, Eigen::Vector3d::Zero()),
                  {MakeDetection({{green, 0.7}, {blue, 0.3}}, {0.003, 0.1, 0.08}, {0.1, 2.9, 0.31})}));
  return server.state();
}

TEST(SceneModelSnapshot, TextRoundTripIsExact) {
  const ServerState state = SomeState();
  ASSERT_GE(state.scene.objects.size(), 2u);
  const ServerState parsed = ParseState(FormatState(state));
  EXPECT_TRUE(parsed == state);
  EXPECT_EQ(FormatState(parsed), FormatState(state));
}

TEST(SceneModelSnapshot, CorruptSnapshotNamesTheLine) {
  std::string text = FormatState(SomeState());
  text.replace(text.find("component"), 9, "compnent");
  try {
    ParseState(text);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line "), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseState("garbage"), std::runtime_error);
  EXPECT_THROW(ParseState(FormatState(SomeState()).substr(0, 300)), std::runtime_error);
}

TEST(SceneModelSnapshot, ServerRestoresWhatItSaved) {
  const auto dir = std::filesystem::temp_directory_path() / ("scene_model_unit_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ServerConfig config;
  config.snapshot_file = (dir / "model.txt").string();
  SceneModelServer server(config);
  server.SetState(SomeState());
  server.InsertCloud(testing::BoxFrontFace({0.1, -0.05, 0.0}, {0.2, 0.05, 0.1}, 0.005), kEye);
  server.SaveSnapshot();
  server.SaveMapSnapshot();
  EXPECT_FALSE(std::filesystem::exists(config.snapshot_file + ".tmp"));
  SceneModelServer restored(config);
  ASSERT_TRUE(restored.RestoreSnapshot());
  EXPECT_TRUE(restored.state() == server.state());
  EXPECT_EQ(restored.map().BinaryData(), server.map().BinaryData());
  std::filesystem::remove_all(dir);
}

TEST(OccupancyMap, BoxLeavesFreeSpaceInFrontAndUnknownBehind) {
  ServerConfig config;
  SceneModelServer server(config);
  const Eigen::Vector3d eye(-0.55, 0.0, 0.05);  // on the table's edge, looking along +x
  server.InsertCloud(testing::BoxFrontFace({0.0, -0.1, 0.0}, {0.1, 0.1, 0.2}, 0.004), eye);
  const OccupancyMap& map = server.map();
  EXPECT_EQ(map.At({-0.3, 0.0, 0.05}), Occupancy::kFree);
  EXPECT_EQ(map.At({-0.1, 0.05, 0.1}), Occupancy::kFree);
  EXPECT_EQ(map.At({0.003, 0.0, 0.1}), Occupancy::kOccupied);
  EXPECT_EQ(map.At({0.05, 0.0, 0.1}), Occupancy::kUnknown);   // inside the box
  EXPECT_EQ(map.At({0.3, 0.0, 0.1}), Occupancy::kUnknown);    // in its shadow
  EXPECT_EQ(map.At({-0.3, 0.3, 0.05}), Occupancy::kUnknown);  // no ray went there
  EXPECT_TRUE(map.SegmentBlocked(eye, {0.3, 0.0, 0.1}));
  EXPECT_FALSE(map.SegmentBlocked(eye, {-0.1, 0.0, 0.1}));
  const auto counts = map.CountVoxels();
  EXPECT_GT(counts.free, 1000u);
  EXPECT_GT(counts.occupied, 100u);
  EXPECT_EQ(counts.unknown, map.UnknownVoxelCentres().size());
  EXPECT_FALSE(map.BinaryData().empty());
}

TEST(OccupancyMap, OutsideTheWorkspaceNothingIsMapped) {
  SceneModelServer server{ServerConfig{}};
  server.InsertCloud(testing::BoxFrontFace({2.0, -0.1, 0.0}, {2.1, 0.1, 0.2}, 0.01), {1.5, 0.0, 0.1});
  EXPECT_EQ(server.map().At({1.8, 0.0, 0.1}), Occupancy::kUnknown);
  EXPECT_EQ(server.map().LeafCount(), 0u);
}

std::vector<std::uint8_t> PackXyz(const std::vector<Eigen::Vector3f>& points, std::uint32_t point_step) {
  std::vector<std::uint8_t> data(points.size() * point_step, 0);
  for (std::size_t i = 0; i < points.size(); ++i) std::memcpy(&data[i * point_step], points[i].data(), 12);
  return data;
}

CloudLayout XyzLayout(std::uint32_t width, std::uint32_t point_step) {
  CloudLayout layout;
  layout.width = width;
  layout.height = 1;
  layout.point_step = point_step;
  layout.row_step = width * point_step;
  layout.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  return layout;
}

TEST(ExtractXyz, ReadsPointsAndSkipsHoles) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> points = {{1, 2, 3}, {nan, nan, nan}, {4, 5, 6}};
  const auto data = PackXyz(points, 16);
  const auto xyz = ExtractXyz(XyzLayout(3, 16), data);
  ASSERT_EQ(xyz.size(), 2u);
  EXPECT_EQ(xyz[1], Eigen::Vector3f(4, 5, 6));
}

TEST(ExtractXyz, RejectsBadLayoutsNamingTheField) {
  const auto data = PackXyz({{1, 2, 3}, {4, 5, 6}}, 16);
  auto expect_reject = [&](CloudLayout layout, std::span<const std::uint8_t> bytes, const std::string& field) {
    try {
      ExtractXyz(layout, bytes);
      ADD_FAILURE() << "accepted, expected an error on " << field;
    } catch (const estimation::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto layout = XyzLayout(2, 16);
  layout.fields[2].datatype = 8;
  expect_reject(layout, data, "fields.z");
  layout = XyzLayout(2, 16);
  layout.fields.pop_back();
  expect_reject(layout, data, "no field z");
  layout = XyzLayout(2, 16);
  layout.fields[1].offset = 14;
  expect_reject(layout, data, "fields.y.offset");
  expect_reject(XyzLayout(2, 16), std::span(data).first(20), "data");
  layout = XyzLayout(2, 16);
  layout.row_step = 8;
  expect_reject(layout, data, "row_step");
  layout = XyzLayout(2, 16);
  layout.is_bigendian = true;
  expect_reject(layout, data, "is_bigendian");
}

TEST(Markers, EllipsoidAxesAreThe97PercentQuantile) {
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01 * 0.01, 0.02 * 0.02, 0.03 * 0.03).asDiagonal();
  const Ellipsoid e = CovarianceEllipsoid({1, 2, 3}, cov);
  // Eigen sorts eigenvalues ascending: the axes come out x, y, z.
  EXPECT_NEAR(e.diameters_m[0], 2 * 0.01 * std::sqrt(kChiSquare3Quantile97), 1e-9);
  EXPECT_NEAR(e.diameters_m[2], 2 * 0.03 * std::sqrt(kChiSquare3Quantile97), 1e-9);
  EXPECT_NEAR(std::abs(e.orientation.w()), 1.0, 1e-9);
  EXPECT_GT(e.orientation.toRotationMatrix().determinant(), 0.0);
}

TEST(Markers, OneGlyphPerComponentAndALabelPerObject) {
  const ServerState state = SomeState();
  const SceneGlyphs glyphs = MakeGlyphs(state.scene);
  std::size_t components = 0;
  for (const auto& o : state.scene.objects) components += o.belief.components.size();
  EXPECT_EQ(glyphs.components.size(), components);
  EXPECT_EQ(glyphs.labels.size(), state.scene.objects.size());
  for (const auto& g : glyphs.components) EXPECT_NEAR((g.axis_end_m - g.axis_start_m).norm(), 0.1, 1e-12);
}

}  // namespace
}  // namespace nextview::scene_model
