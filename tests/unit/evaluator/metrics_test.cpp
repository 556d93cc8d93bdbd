// components/evaluator: matching and scoring on synthetic scene models whose answers are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/estimation/pose.hpp"
#include "components/evaluator/metrics.hpp"
#include "components/evaluator/plots.hpp"
#include "tests/unit/sim/test_database.hpp"

namespace nextview::evaluator {
namespace {

using sim::testing::TestDatabase;

estimation::ObjectHypothesis Hypothesis(estimation::InstanceId id, const sim::ObjectClass& c,
                                        const Eigen::Isometry3d& X, double sigma_m = 0.003) {
  estimation::ObjectHypothesis h;
  h.instance_id = id;
  estimation::MixtureComponent component;
  component.class_id = c.id;
  component.weight = 1.0;
  component.gaussian.mean =
      estimation::MakePose(X.translation(), estimation::RotationVectorFromRotationMatrix(X.rotation()));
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
  // Every turn about the axis scores ADD-S 0: the model points are a sparse sample, and
  // without the symmetric equivalent some turns put them up to half their spacing (up to
  // 18 mm on a bowl) from their nearest neighbours.
  double worst_m = 0.0;
  for (int k = 0; k < 63; ++k) {
    scene.objects[0] = Hypothesis(1, tin, At(0.0, 0.0, 0.1 * k));
    worst_m = std::max(worst_m, Evaluate(scene, truth, db).objects[0].add_s_m);
  }
  EXPECT_LT(worst_m, 1e-9);
  // A tilt is no symmetry: it still counts.
  Eigen::Isometry3d tilted = At(0.0, 0.0, 0.0);
  tilted.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  scene.objects[0] = Hypothesis(1, tin, tilted);
  EXPECT_GT(Evaluate(scene, truth, db).objects[0].add_s_m, 0.003);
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

#include "components/evaluator/statistics.hpp"

namespace nextview::evaluator {
namespace {

TEST(Statistics, MeanIntervalMatchesHandComputation) {
  const std::vector<double> v{1, 2, 3, 4, 5};
  const auto r = Mean95(v);
  EXPECT_DOUBLE_EQ(r.mean, 3.0);
  // sd = sqrt(2.5), t(4) = 2.776: 2.776 * 1.5811 / 2.2361 = 1.963
  EXPECT_NEAR(r.half_width_95, 1.963, 1e-3);
  EXPECT_EQ(Mean95(std::vector<double>{7}).half_width_95, 0.0);
}

TEST(Statistics, WilcoxonAgainstKnownValues) {
  // Every one of 10 pairs lower: exact two-sided p = 2 / 2^10.
  std::vector<double> a(10), b(10);
  for (int i = 0; i < 10; ++i) {
    a[static_cast<std::size_t>(i)] = i;
    b[static_cast<std::size_t>(i)] = i + 1 + 0.1 * i;
  }
  auto r = WilcoxonSignedRank(a, b);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.w_plus, 0.0);
  EXPECT_NEAR(r.p_two_sided, 2.0 / 1024.0, 1e-12);
  // Identical samples: nothing to test.
  EXPECT_EQ(WilcoxonSignedRank(a, a).p_two_sided, 1.0);
  // A textbook case (differences 1..8 with signs + + - + + + - +): W+ = 1+2+4+5+6+8 = 26,
  // exact two-sided p = 2 * P(W+ >= 26 | n = 8) = 2 * 40 / 256 = 0.3125 (40 of the 256 sign
  // patterns have W- <= 10, counted by enumeration).
  const std::vector<double> x{1, 2, -3, 4, 5, 6, -7, 8}, zero(8, 0.0);
  r = WilcoxonSignedRank(x, zero);
  EXPECT_EQ(r.w_plus, 26.0);
  EXPECT_NEAR(r.p_two_sided, 0.3125, 1e-12);
  // Large n uses the normal approximation and still finds a clear shift.
  std::vector<double> big_a(80), big_b(80);
  for (int i = 0; i < 80; ++i) {
    big_a[static_cast<std::size_t>(i)] = i % 7;
    big_b[static_cast<std::size_t>(i)] = i % 7 + (i % 3 == 0 ? 0 : 1);
  }
  r = WilcoxonSignedRank(big_a, big_b);
  EXPECT_FALSE(r.exact);
  EXPECT_LT(r.p_two_sided, 1e-6);
  EXPECT_THROW((void)WilcoxonSignedRank(big_a, a), std::invalid_argument);
}

}  // namespace
}  // namespace nextview::evaluator

namespace nextview::evaluator {
namespace {

TEST(Charts, BarAndLineChartsAreWritten) {
  const auto dir = std::filesystem::temp_directory_path() / ("nv-charts-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  WriteBarChart(dir / "bars.png", {"steps", "steps", {"greedy", "random"}, {1.7, 3.2}, {0.2, 0.4}});
  LineChart lines{
      "rates", "iteration", "rate", {{"greedy", {1, 2, 3}, {0.5, 0.9, 1.0}}, {"random", {1, 2}, {0.4, 0.6}}}, 0.0, 1.0};
  WriteLineChart(dir / "lines.png", lines);
  EXPECT_GT(std::filesystem::file_size(dir / "bars.png"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir / "lines.png"), 1000u);
  EXPECT_THROW(WriteBarChart(dir / "missing-dir" / "x.png", {"t", "y", {"a"}, {1.0}, {0.0}}), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace nextview::evaluator
