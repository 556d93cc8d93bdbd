// components/evaluator: matching and scoring on synthetic scene models whose answers are known.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/estimation/pose.hpp"
#include "components/evaluator/metrics.hpp"
#include "components/evaluator/plots.hpp"
#include "tests/unit/sim/test_database.hpp"

namespace nextview::evaluator {
namespace {

using sim::testing::TestDatabase;

estimation::ObjectHypothesis Hypothesis(estimation::InstanceId id, const sim::ObjectClass& c, const Eigen::Isometry3d& X,
                                        double sigma_m = 0.003) {
  estimation::ObjectHypothesis h;
  h.instance_id = id;
  estimation::MixtureComponent component;
  component.class_id = c.id;
  component.weight = 1.0;
  component.gaussian.mean = estimation::MakePose(X.translation(), estimation::RotationVectorFromRotationMatrix(X.rotation()));
  component.gaussian.covariance = estimation::Matrix6d::Identity() * sigma_m * sigma_m;
  component.gaussian.covariance.bottomRightCorner<3, 3>() *= 100.0;
  h.belief.components.push_back(component);
  return h;
}

Eigen::Isometry3d At(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, 0.08);
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

std::vector<TrueObject> Truth(const sim::ObjectDatabase& db) {
  const auto& a = db.Get("soup_box_green");
  const auto& b = db.Get("salt_box");
  return {{1, a.id, a.name, At(0.1, 0.0, 0.3)}, {2, b.id, b.name, At(-0.15, 0.1, -1.0)}};
}

TEST(Metrics, PerfectModelIsAllRightWithSmallNees) {
  const auto& db = TestDatabase();
  const auto truth = Truth(db);
  estimation::Scene scene;
  scene.objects.push_back(Hypothesis(7, db.Get("salt_box"), truth[1].X_world_object));
  scene.objects.push_back(Hypothesis(3, db.Get("soup_box_green"), truth[0].X_world_object));
  const SceneResult r = Evaluate(scene, truth, db);
  EXPECT_EQ(r.detected, 2);
  EXPECT_EQ(r.class_right, 2);
  EXPECT_EQ(r.recognized, 2);
  EXPECT_EQ(r.false_hypotheses, 0);
  EXPECT_DOUBLE_EQ(r.RecognitionRate(), 1.0);
  EXPECT_EQ(r.objects[0].hypothesis_id, 3u) << "matched by position, not by order";
  EXPECT_EQ(r.objects[1].hypothesis_id, 7u);
  EXPECT_NEAR(r.objects[0].add_s_m, 0.0, 1e-9);
  EXPECT_NEAR(r.objects[0].nees, 0.0, 1e-9);
}

TEST(Metrics, WrongClassOffPoseMissingAndFalse) {
  const auto& db = TestDatabase();
  const auto truth = Truth(db);
  estimation::Scene scene;
  // Object 1 seen as its look-alike: detected, class wrong, so not recognized.
  scene.objects.push_back(Hypothesis(1, db.Get("soup_box_blue"), truth[0].X_world_object));
  // Object 2 missed; a false hypothesis far from anything.
  scene.objects.push_back(Hypothesis(2, db.Get("salt_box"), At(0.4, -0.3, 0.0)));
  SceneResult r = Evaluate(scene, truth, db);
  EXPECT_EQ(r.detected, 1);
  EXPECT_EQ(r.class_right, 0);
  EXPECT_EQ(r.recognized, 0);
  EXPECT_EQ(r.false_hypotheses, 1);
  EXPECT_FALSE(r.objects[1].detected);

  // Right class, 8.5 cm off: detected and class right, pose not accurate (10% of ~0.2 m).
  scene.objects[0] = Hypothesis(1, db.Get("soup_box_green"), At(0.16, 0.06, 0.3));
  r = Evaluate(scene, truth, db);
  EXPECT_TRUE(r.objects[0].class_right);
  EXPECT_FALSE(r.objects[0].pose_accurate);
  EXPECT_NEAR(r.objects[0].position_error_m, std::hypot(0.06, 0.06), 1e-9);
  EXPECT_GT(r.objects[0].nees, 100.0) << "8 cm with a 3 mm sigma is far outside";
}

TEST(Metrics, SymmetricObjectsAreScoredModuloTheirSymmetry) {
  const auto& db = TestDatabase();
  const auto& tin = db.Get("cookie_tin");  // continuous symmetry about z
  ASSERT_EQ(tin.shape.symmetry.kind, estimation::Symmetry::Kind::kContinuousZ);
  const std::vector<TrueObject> truth{{1, tin.id, tin.name, At(0.0, 0.0, 0.0)}};
  estimation::Scene scene;
  scene.objects.push_back(Hypothesis(1, tin, At(0.0, 0.0, 2.0)));  // turned about its axis
  const SceneResult r = Evaluate(scene, truth, db);
  EXPECT_NEAR(r.objects[0].angle_error_rad, 0.0, 1e-9);
  EXPECT_TRUE(r.objects[0].pose_accurate);
}

TEST(Metrics, CovariancePlotIsWritten) {
  const auto& db = TestDatabase();
  const auto truth = Truth(db);
  estimation::Scene scene;
  scene.objects.push_back(Hypothesis(1, db.Get("soup_box_green"), truth[0].X_world_object, 0.02));
  const auto path = std::filesystem::temp_directory_path() / ("nv-plot-" + std::to_string(::getpid()) + ".png");
  WriteCovariancePlot(path, scene, truth, db, {sim::MakeViewpoints({}), 6, "test"});
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace nextview::evaluator
