// The scene model's visualization geometry without DDS: object frames (/tf), class shapes
// and the revolved-profile mesh (scene_model/markers), the OctoMap as cubes
// (scene_model/octomap_markers).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "components/scene_model/markers.hpp"
#include "components/scene_model/voxel_markers.hpp"
#include "fixtures.hpp"

namespace nextview::scene_model {
namespace {

using estimation::ClassId;
using estimation::MixtureComponent;
using testing::ClassIdOf;

MixtureComponent Component(ClassId class_id, double weight, const Eigen::Vector3d& p, const Eigen::Vector3d& r) {
  MixtureComponent c;
  c.class_id = class_id;
  c.weight = weight;
  c.gaussian.mean = estimation::MakePose(p, r);
  c.gaussian.covariance = 1e-4 * estimation::Matrix6d::Identity();
  return c;
}

estimation::ObjectHypothesis Object(estimation::InstanceId id, std::vector<MixtureComponent> components) {
  estimation::ObjectHypothesis o;
  o.instance_id = id;
  o.belief.components = std::move(components);
  return o;
}

void ExpectSameTransform(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-9) << a.matrix() << "\nvs\n" << b.matrix();
}

TEST(ObjectFrames, EachObjectsFrameIsItsDominantComponentsMean) {
  const ClassId box = ClassIdOf("salt_box");
  estimation::Scene scene;
  // Two modes of a box flipped end over end (rotation vectors near pi on either side): the
  // mixture's mean would lie between them; the frame is the heavier mode.
  const Eigen::Vector3d r_heavy(0.0, 3.1, 0.0), r_light(0.0, -3.0, 0.1);
  scene.objects.push_back(
      Object(4, {Component(box, 0.35, {0.1, 0.0, 0.07}, r_light), Component(box, 0.65, {0.11, 0.01, 0.08}, r_heavy)}));
  scene.objects.push_back(Object(9, {Component(box, 1.0, {-0.2, 0.3, 0.05}, {0.0, 0.0, 0.4})}));
  const auto frames = MakeObjectFrames(scene);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].instance_id, 4u);
  EXPECT_EQ(frames[1].instance_id, 9u);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translation() = Eigen::Vector3d(0.11, 0.01, 0.08);
  expected.linear() = Eigen::AngleAxisd(r_heavy.norm(), r_heavy.normalized()).toRotationMatrix();
  ExpectSameTransform(frames[0].X_world_object, expected);
  expected.translation() = Eigen::Vector3d(-0.2, 0.3, 0.05);
  expected.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ExpectSameTransform(frames[1].X_world_object, expected);
  EXPECT_EQ(ObjectFrameName(9), "object_9");
}

TEST(ObjectFrames, EqualWeightsTakeTheFirstComponent) {
  const ClassId box = ClassIdOf("salt_box");
  const auto object =
      Object(1, {Component(box, 0.5, {0.1, 0, 0}, {0, 0, 0}), Component(box, 0.5, {0.2, 0, 0}, {0, 0, 0})});
  EXPECT_EQ(DominantComponent(object.belief).gaussian.mean.x(), 0.1);
}

ShapeGlyph OnlyShape(const estimation::ObjectHypothesis& object) {
  estimation::Scene scene;
  scene.objects.push_back(object);
  const auto shapes = MakeShapeGlyphs(scene, CatalogueGeometry());
  EXPECT_EQ(shapes.size(), 1u);
  return shapes.empty() ? ShapeGlyph{} : shapes[0];
}

TEST(ShapeGlyphs, BoxIsACubeOfItsFullExtentsAtTheObjectsFrame) {
  const auto object = Object(3, {Component(ClassIdOf("salt_box"), 1.0, {0.1, -0.1, 0.07}, {0.0, 0.0, 0.7})});
  const ShapeGlyph shape = OnlyShape(object);
  EXPECT_EQ(shape.kind, ClassGeometry::Kind::kBox);
  EXPECT_EQ(shape.instance_id, 3u);
  EXPECT_NEAR((shape.scale_m - Eigen::Vector3d(0.09, 0.05, 0.14)).norm(), 0.0, 1e-12);  // the catalogue's salt box
  EXPECT_TRUE(shape.triangles_object_m.empty());
  ExpectSameTransform(shape.X_world_object, MakeObjectFrames({{object}, 4})[0].X_world_object);
}

TEST(ShapeGlyphs, CylinderIsScaledByDiameterAndHeight) {
  const ShapeGlyph shape =
      OnlyShape(Object(1, {Component(ClassIdOf("soup_can_tomato"), 1.0, {0, 0, 0.05}, {0, 0, 0})}));
  EXPECT_EQ(shape.kind, ClassGeometry::Kind::kCylinder);
  EXPECT_NEAR((shape.scale_m - Eigen::Vector3d(0.075, 0.075, 0.105)).norm(), 0.0, 1e-12);
}

TEST(ShapeGlyphs, BottleIsItsRevolvedProfileAtUnitScale) {
  const ClassId bottle = ClassIdOf("water_bottle_still");
  const ShapeGlyph shape = OnlyShape(Object(1, {Component(bottle, 1.0, {0, 0, 0.125}, {0.2, 0, 0})}));
  EXPECT_EQ(shape.kind, ClassGeometry::Kind::kRevolved);
  EXPECT_EQ(shape.scale_m, Eigen::Vector3d::Ones());
  EXPECT_EQ(shape.triangles_object_m.size(), 3u * 240u);  // 5 profile points, 24 segments
  const ClassGeometry* g = CatalogueGeometry()(bottle);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(shape.triangles_object_m, RevolvedProfileMesh(g->profile_m, 24));
  // Radius 4 cm, height 25 cm about the centre.
  double r_max = 0, z_min = 1, z_max = -1;
  for (const auto& p : shape.triangles_object_m) {
    r_max = std::max(r_max, std::hypot(p.x(), p.y()));
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  EXPECT_NEAR(r_max, 0.04, 1e-12);
  EXPECT_NEAR(z_min, -0.125, 1e-12);
  EXPECT_NEAR(z_max, 0.125, 1e-12);
}

TEST(ShapeGlyphs, MostProbableClassIsDrawnAtTheDominantComponentsMean) {
  // Dominant component: the salt box (0.4); most probable class: the can (0.3 + 0.3).
  const auto object = Object(2, {Component(ClassIdOf("salt_box"), 0.4, {0.1, 0.0, 0.07}, {0, 0, 0.2}),
                                 Component(ClassIdOf("soup_can_pea"), 0.3, {0.2, 0.0, 0.05}, {0, 0, 0}),
                                 Component(ClassIdOf("soup_can_pea"), 0.3, {0.3, 0.0, 0.05}, {0, 0, 0})});
  const ShapeGlyph shape = OnlyShape(object);
  EXPECT_EQ(shape.class_id, ClassIdOf("soup_can_pea"));
  EXPECT_NEAR(shape.probability, 0.6, 1e-12);
  EXPECT_EQ(shape.kind, ClassGeometry::Kind::kCylinder);
  EXPECT_NEAR(shape.X_world_object.translation().x(), 0.1, 1e-12);
}

TEST(ShapeGlyphs, UnknownClassIsLeftOut) {
  estimation::Scene scene;
  scene.objects.push_back(Object(1, {Component(9999, 1.0, {0, 0, 0}, {0, 0, 0})}));
  EXPECT_TRUE(MakeShapeGlyphs(scene, CatalogueGeometry()).empty());
}

TEST(ShapeGlyphs, ColoursAreStablePerClassAndAlphaHasAFloor) {
  const Rgb a = ClassColour(5), b = ClassColour(5), c = ClassColour(6);
  EXPECT_EQ(std::tie(a.r, a.g, a.b), std::tie(b.r, b.g, b.b));
  EXPECT_GT(std::abs(a.r - c.r) + std::abs(a.g - c.g) + std::abs(a.b - c.b), 0.3);  // neighbours far apart
  for (const double v : {a.r, a.g, a.b}) {
    EXPECT_GE(v, 0.2);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_DOUBLE_EQ(ShapeAlpha(0.05), 0.3);
  EXPECT_DOUBLE_EQ(ShapeAlpha(0.8), 0.8);
  EXPECT_DOUBLE_EQ(ShapeAlpha(1.0), 1.0);
}

using Edge = std::tuple<double, double, double, double, double, double>;
Edge EdgeOf(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}; }

TEST(RevolvedProfileMesh, IsClosedWithOutwardNormalsAndVerticesOnTheProfile) {
  // A bottle's profile: bevelled foot, body, shoulder, neck.
  const std::vector<Eigen::Vector2d> profile = {
      {0.035, -0.1}, {0.04, -0.09}, {0.04, 0.02}, {0.015, 0.06}, {0.015, 0.1}};
  constexpr int kSegments = 16;
  const auto mesh = RevolvedProfileMesh(profile, kSegments);
  ASSERT_EQ(mesh.size() % 3, 0u);
  EXPECT_EQ(mesh.size() / 3, 2u * kSegments * (profile.size() - 1) + 2u * kSegments);
  // Closed and consistently oriented: every directed edge has exactly one opposite edge.
  std::map<Edge, int> edges;
  for (std::size_t t = 0; t < mesh.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++edges[EdgeOf(mesh[t + k], mesh[t + (k + 1) % 3])];
  for (const auto& [edge, n] : edges) {
    EXPECT_EQ(n, 1);
    const auto [ax, ay, az, bx, by, bz] = edge;
    const auto opposite = edges.find({bx, by, bz, ax, ay, az});
    ASSERT_NE(opposite, edges.end()) << "open edge";
    EXPECT_EQ(opposite->second, 1);
  }
  for (std::size_t t = 0; t < mesh.size(); t += 3) {
    const Eigen::Vector3d &a = mesh[t], &b = mesh[t + 1], &c = mesh[t + 2];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    ASSERT_GT(n.norm(), 1e-12) << "degenerate triangle " << t / 3;
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const bool cap = a.z() == b.z() && b.z() == c.z() && (a.z() == profile.front().y() || a.z() == profile.back().y());
    if (cap) {
      EXPECT_GT(n.z() * centroid.z(), 0.0) << "cap normal points inwards, triangle " << t / 3;
    } else {
      EXPECT_GT(n.x() * centroid.x() + n.y() * centroid.y(), 0.0) << "side normal points inwards, triangle " << t / 3;
    }
  }
  // Every vertex lies on the revolved profile: the radius of its profile point at its height.
  for (const auto& p : mesh) {
    const double r = std::hypot(p.x(), p.y());
    bool on_profile = r < 1e-12;  // a cap's centre
    for (const auto& rz : profile) on_profile = on_profile || (p.z() == rz.y() && std::abs(r - rz.x()) < 1e-12);
    EXPECT_TRUE(on_profile) << p.transpose();
  }
}

TEST(RevolvedProfileMesh, PointedEndsNeedNoDisc) {
  const std::vector<Eigen::Vector2d> cone = {{0.05, 0.0}, {0.0, 0.1}};
  EXPECT_EQ(RevolvedProfileMesh(cone, 12).size(), 3u * (12 + 12));  // one triangle per segment, the bottom disc
}

// --- The OctoMap as cubes ---

// Binary fractions, so the grids' arithmetic is exact.
constexpr double kResolution = 1.0 / 32;
const MapBounds kWorkspace{{-0.25, -0.25, 0.0}, {0.25, 0.25, 0.25}};

TEST(VoxelMarkers, AnUnobservedWorkspaceIsAllUnknownAtTheMapResolutionAndCoarser) {
  // The map reaches past the workspace (as the server's margins do); no unknown cube outside.
  const MapBounds bounds{kWorkspace.min_world_m - Eigen::Vector3d(0, 0, 2 * kResolution),
                         kWorkspace.max_world_m + Eigen::Vector3d(0, 0, 0.125)};
  const OccupancyMap map(kResolution, bounds, 3.0);
  const double volume = (kWorkspace.max_world_m - kWorkspace.min_world_m).prod();
  for (const double voxel : {kResolution, 2 * kResolution, 4 * kResolution}) {
    const VoxelMarkers markers = MakeVoxelMarkers(map, kWorkspace, voxel);
    EXPECT_EQ(markers.voxel_m, voxel);
    EXPECT_TRUE(markers.occupied_centres_world_m.empty());
    EXPECT_EQ(markers.unknown_centres_world_m.size(),
              static_cast<std::size_t>(std::lround(volume / std::pow(voxel, 3))))
        << voxel;
    for (const auto& c : markers.unknown_centres_world_m) EXPECT_TRUE(kWorkspace.Contains(c)) << c.transpose();
  }
}

TEST(VoxelMarkers, OccupiedCellsOfAHandMadeMapAndTheUnknownRest) {
  OccupancyMap map(kResolution, kWorkspace, 3.0);
  // Three rays along +x at one height end in three cells; the two far ones share a 2x cube.
  const Eigen::Vector3d sensor(-0.24, 0.01, 0.11);
  const std::vector<Eigen::Vector3f> points = {{0.01f, 0.01f, 0.11f}, {0.13f, 0.01f, 0.11f}, {0.16f, 0.01f, 0.11f}};
  map.Insert(points, sensor);
  const auto counts = map.CountVoxels();
  ASSERT_EQ(counts.occupied, 3u);
  const VoxelMarkers fine = MakeVoxelMarkers(map, kWorkspace, kResolution);
  ASSERT_EQ(fine.occupied_centres_world_m.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d expected = (points[i].cast<double>() / kResolution).array().floor().matrix() * kResolution +
                                     Eigen::Vector3d::Constant(kResolution / 2);
    EXPECT_LT((fine.occupied_centres_world_m[i] - expected).norm(), 1e-12) << i;
    EXPECT_EQ(map.At(fine.occupied_centres_world_m[i]), Occupancy::kOccupied);
  }
  // At the map's resolution the cubes are the map: unknown as CountVoxels counts it.
  EXPECT_EQ(fine.unknown_centres_world_m.size(), counts.unknown);
  for (const auto& c : fine.unknown_centres_world_m) EXPECT_EQ(map.At(c), Occupancy::kUnknown);
  // Twice as coarse: 0.13 and 0.16 fall in one cube (0.125 .. 0.1875).
  const VoxelMarkers coarse = MakeVoxelMarkers(map, kWorkspace, 2 * kResolution);
  EXPECT_EQ(coarse.occupied_centres_world_m.size(), 2u);
  // A cube is unknown when most of its 8 map voxels are: the ray's free voxels fill at most
  // 2 of each cube it passes through.
  const std::size_t cubes = 8 * 8 * 4;
  EXPECT_EQ(coarse.unknown_centres_world_m.size(), cubes - coarse.occupied_centres_world_m.size());
}

TEST(VoxelMarkers, OccupiedAboveTheWorkspaceIsShownUnknownThereIsNot) {
  const MapBounds bounds{kWorkspace.min_world_m, kWorkspace.max_world_m + Eigen::Vector3d(0, 0, 0.125)};
  OccupancyMap map(kResolution, bounds, 3.0);
  const std::vector<Eigen::Vector3f> top = {{0.0f, 0.0f, 0.3f}};  // a tall object's top
  map.Insert(top, Eigen::Vector3d(0.0, 0.0, 0.36));
  const VoxelMarkers markers = MakeVoxelMarkers(map, kWorkspace, kResolution);
  ASSERT_EQ(markers.occupied_centres_world_m.size(), 1u);
  EXPECT_GT(markers.occupied_centres_world_m[0].z(), kWorkspace.max_world_m.z());
  EXPECT_EQ(markers.unknown_centres_world_m.size(), 16u * 16u * 8u);
}

}  // namespace
}  // namespace nextview::scene_model
