#include "common/sim/scene.hpp"

#include <gtest/gtest.h>

#include <set>

#include "common/sim/camera.hpp"
#include "tests/unit/sim/test_database.hpp"

namespace nextview::sim {
namespace {

const std::filesystem::path kData = NEXTVIEW_SIM_TEST_DATA;

std::string LoadError(const std::string& file) {
  try {
    (void)LoadScene(kData / file, testing::TestDatabase());
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, KitchenFig4HasElevenObjectsOfNineClassesWithTwoStackedLookAlikeSoupBoxes) {
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = KitchenFig4(db);
  EXPECT_EQ(scene.name, "kitchen-fig4");
  ASSERT_EQ(scene.objects.size(), 11u);
  std::set<std::string> classes;
  for (const auto& o : scene.objects) classes.insert(o.class_name);
  EXPECT_EQ(classes.size(), 9u);
  EXPECT_TRUE(CheckScene(scene, db).empty());
  const SceneObject& bottom = scene.objects[0];
  const SceneObject& top = scene.objects[1];
  EXPECT_EQ(db.Get(bottom.class_name).family, db.Get(top.class_name).family);
  EXPECT_NE(bottom.class_name, top.class_name);
  // The upper box rests on the lower one: 4 cm higher, overlapping footprints.
  EXPECT_NEAR(top.X_world_object.translation().z() - bottom.X_world_object.translation().z(), 0.04, 1e-9);
  EXPECT_LT((top.X_world_object.translation() - bottom.X_world_object.translation()).head<2>().norm(), 0.05);
}

TEST(Scene, YamlRoundTripKeepsClassesAndPoses) {
  const ObjectDatabase& db = testing::TestDatabase();
  const Scene scene = KitchenFig4(db);
  const Scene again = ParseScene(SceneToYaml(scene), "round-trip", db);
  ASSERT_EQ(again.objects.size(), scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    EXPECT_EQ(again.objects[i].class_name, scene.objects[i].class_name);
    EXPECT_TRUE(again.objects[i].X_world_object.isApprox(scene.objects[i].X_world_object, 1e-9));
  }
}

TEST(Scene, UnknownClassIsReportedWithFileAndLine) {
  const std::string error = LoadError("unknown_class.yaml");
  EXPECT_NE(error.find("unknown_class.yaml:6:"), std::string::npos) << error;
  EXPECT_NE(error.find("flux_capacitor"), std::string::npos) << error;
}

TEST(Scene, MalformedYamlIsReportedWithFileAndLine) {
  const std::string error = LoadError("malformed.yaml");
  EXPECT_NE(error.find("malformed.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("malformed YAML"), std::string::npos) << error;
  const std::string bad_position = LoadError("bad_position.yaml");
  EXPECT_NE(bad_position.find("bad_position.yaml:7:"), std::string::npos) << bad_position;
}

TEST(Scene, IntersectingObjectsAreReportedWithFileLineAndBothObjects) {
  const std::string error = LoadError("intersecting.yaml");
  EXPECT_NE(error.find("intersecting.yaml:8:"), std::string::npos) << error;
  EXPECT_NE(error.find("object 3 (ham_tin) intersects object 1 (salt_box)"), std::string::npos) << error;
}

TEST(Scene, ObjectBelowTheTableTopIsReported) {
  const std::string error = LoadError("below_table.yaml");
  EXPECT_NE(error.find("below_table.yaml:4:"), std::string::npos) << error;
  EXPECT_NE(error.find("below the table top"), std::string::npos) << error;
}

TEST(Scene, MissingFileIsReportedByName) {
  EXPECT_NE(LoadError("no_such_scene.yaml").find("no_such_scene.yaml"), std::string::npos);
}

// The texts the camera's `scene` option and the evaluation's runs.csv name scenes by.
TEST(Scene, FromSpecNamesKitchenRandomScenesAndFilesAndRejectsAMalformedRandomOne) {
  const ObjectDatabase& db = testing::TestDatabase();
  EXPECT_EQ(SceneFromSpec("kitchen-fig4", db).objects.size(), 11u);
  const Scene random = SceneFromSpec("random:7:3", db);
  EXPECT_EQ(random.name, "random:7:3");
  ASSERT_EQ(random.objects.size(), 3u);
  SceneGeneratorConfig config;
  config.object_count = 3;
  const Scene same = GenerateScene(db, config, 7);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_TRUE(random.objects[i].X_world_object.isApprox(same.objects[i].X_world_object, 0.0));
  for (const char* bad : {"random:7", "random:x:3", "random:7:3x", "random:7:101", "random:7:-1"}) {
    try {
      (void)SceneFromSpec(bad, db);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "'" + std::string(bad) + "' is not random:<seed>:<n> with n in [0, 100]");
    }
  }
  EXPECT_THROW((void)SceneFromSpec((kData / "no_such_scene.yaml").string(), db), SceneError);
}

TEST(SceneGenerator, PlacesNonIntersectingObjectsSomeStackedDeterministically) {
  const ObjectDatabase& db = testing::TestDatabase();
  SceneGeneratorConfig config;
  config.object_count = 8;
  config.stack_probability = 0.5;
  int stacked = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const Scene scene = GenerateScene(db, config, seed);
    ASSERT_EQ(scene.objects.size(), 8u);
    const auto problems = CheckScene(scene, db);
    EXPECT_TRUE(problems.empty()) << "seed " << seed << ": " << problems.front().message;
    for (const auto& o : scene.objects) {
      const ObjectClass& c = db.Get(o.class_name);
      // Resting on the table: centre at half its height above it (boxes: the up axis).
      const Eigen::Vector3d up = o.X_world_object.linear().transpose() * Eigen::Vector3d::UnitZ();
      double half_up = c.HeightM() / 2;
      if (c.kind == ShapeKind::kBox) half_up = c.shape.half_extents_m.cwiseProduct(up).cwiseAbs().sum();
      stacked += o.X_world_object.translation().z() > half_up + 1e-6;
    }
    const Scene again = GenerateScene(db, config, seed);
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      EXPECT_TRUE(again.objects[i].X_world_object.isApprox(scene.objects[i].X_world_object, 0.0));
  }
  EXPECT_GE(stacked, 3);
}

TEST(Viewpoints, EightOnACircleLookAtTheTableCentre) {
  const ViewpointConfig config;
  const auto viewpoints = MakeViewpoints(config);
  ASSERT_EQ(viewpoints.size(), 8u);
  const CameraIntrinsics k;
  for (std::size_t i = 0; i < viewpoints.size(); ++i) {
    const Viewpoint& v = viewpoints[i];
    EXPECT_EQ(v.id, i + 1);
    const Eigen::Vector3d eye = v.X_world_camera.translation();
    EXPECT_NEAR(eye.head<2>().norm(), config.radius_m, 1e-12);
    EXPECT_NEAR(eye.z(), config.height_m, 1e-12);
    const Eigen::Vector3d p_camera = v.X_world_camera.inverse() * Eigen::Vector3d(0, 0, config.target_z_m);
    const Eigen::Vector2d uv = k.Project(p_camera);
    EXPECT_NEAR(uv.x(), k.cx, 1e-9);
    EXPECT_NEAR(uv.y(), k.cy, 1e-9);
    // Image "up" points up in the world: the camera's y axis (down) has a negative z.
    EXPECT_LT(v.X_world_camera.linear().col(1).z(), 0);
  }
  ViewpointConfig more;
  more.count = 12;
  more.rings = 2;
  EXPECT_EQ(MakeViewpoints(more).size(), 24u);
}

}  // namespace
}  // namespace nextview::sim
