// common/perception: measurement model (fit, files, frames), feature visibility, ray tests.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/perception/measurement_model.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/camera.hpp"

namespace nextview::perception {
namespace {

using estimation::ObjectShape;

Eigen::Isometry3d At(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(RayHitsShape, BoxInTheWayAndBeside) {
  const ObjectShape box = ObjectShape::Box({0.05, 0.05, 0.05});
  EXPECT_TRUE(RayHitsShape({-1, 0, 0}, {1, 0, 0}, box, At(0, 0, 0)));
  EXPECT_FALSE(RayHitsShape({-1, 0.2, 0}, {1, 0.2, 0}, box, At(0, 0, 0)));
  // A segment that ends on the box surface (a feature of the box itself) is not blocked.
  EXPECT_FALSE(RayHitsShape({-1, 0, 0}, {-0.05, 0, 0}, box, At(0, 0, 0)));
  // Rotated box: 45 degrees about z makes its corner reach x = 0.0707.
  Eigen::Isometry3d X = At(0, 0, 0);
  X.linear() = Eigen::AngleAxisd(estimation::kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(RayHitsShape({0.065, -1, 0}, {0.065, 1, 0}, box, X));
  EXPECT_FALSE(RayHitsShape({0.065, -1, 0}, {0.065, 1, 0}, box, At(0, 0, 0)));
}

TEST(RayHitsShape, Cylinder) {
  const ObjectShape can = ObjectShape::Cylinder(0.04, 0.1);
  EXPECT_TRUE(RayHitsShape({-1, 0.03, 0}, {1, 0.03, 0}, can, At(0, 0, 0)));
  EXPECT_FALSE(RayHitsShape({-1, 0.045, 0}, {1, 0.045, 0}, can, At(0, 0, 0)));
  EXPECT_FALSE(RayHitsShape({-1, 0, 0.06}, {1, 0, 0.06}, can, At(0, 0, 0)));  // above the lid
  EXPECT_TRUE(RayHitsShape({0, 0, 1}, {0, 0, -1}, can, At(0, 0, 0)));         // down the axis
  EXPECT_FALSE(RayHitsShape({-1, 0, 0}, {-0.5, 0, 0}, can, At(0, 0, 0)));     // stops short
}

sim::ObjectClass TwoSidedPlate() {
  sim::ObjectClass c;
  c.px_per_m = 1000.0;
  for (int i = 0; i < 10; ++i) {
    sim::Feature top;
    top.p_object_m = Eigen::Vector3f(0.01f * static_cast<float>(i) - 0.05f, 0.0f, 0.01f);
    top.n_object = Eigen::Vector3f::UnitZ();
    top.size_px = 10.0f;  // 1 cm
    sim::Feature bottom = top;
    bottom.p_object_m.z() = -0.01f;
    bottom.n_object = -Eigen::Vector3f::UnitZ();
    c.features.push_back(top);
    c.features.push_back(bottom);
  }
  return c;
}

TEST(VisibleFeatures, FacingRangeSizeAndImage) {
  const sim::ObjectClass plate = TwoSidedPlate();
  ViewGeometry view;
  view.X_world_camera = sim::LookAt({0.0, -0.3, 0.8}, {0, 0, 0});  // above, slightly in front
  const auto seen = VisibleFeatureIndices(plate, Eigen::Isometry3d::Identity(), view);
  ASSERT_EQ(seen.size(), 10u);
  for (auto i : seen) EXPECT_GT(plate.features[i].n_object.z(), 0.0f) << "only the top faces the camera";

  view.max_range_m = 0.5;
  EXPECT_TRUE(VisibleFeatureIndices(plate, Eigen::Isometry3d::Identity(), view).empty());
  view.max_range_m = 3.0;
  view.min_feature_size_px = 20.0;  // 1 cm at 0.85 m is ~6 px
  EXPECT_TRUE(VisibleFeatureIndices(plate, Eigen::Isometry3d::Identity(), view).empty());
  view.min_feature_size_px = 2.5;
  // Behind the camera / outside the image.
  EXPECT_TRUE(VisibleFeatureIndices(plate, At(0, -2, 2), view).empty());
}

TEST(MeasurementModel, DefaultIsValidAndGrowsWithDistance) {
  const MeasurementModel m = MeasurementModel::Default();
  m.Validate();
  const Matrix6d near = m.CovarianceCamera(0.5, 30);
  const Matrix6d far = m.CovarianceCamera(1.0, 30);
  EXPECT_GT(far(2, 2), 3.0 * near(2, 2)) << "depth variance grows with d^4";
  EXPECT_GT(far(0, 0), 2.0 * near(0, 0));
  EXPECT_LT(m.CovarianceCamera(1.0, 120)(0, 0), far(0, 0)) << "more features, less spread";
  EXPECT_LT(m.DetectionProbability(0), 0.1);
  EXPECT_GT(m.DetectionProbability(100), 0.9);
}

TEST(MeasurementModel, WorldCovarianceHasDepthAlongTheViewingDirection) {
  const MeasurementModel m = MeasurementModel::Default();
  // Camera on the -x axis looking at the origin: its optical z is world +x.
  const Eigen::Isometry3d X_world_camera = sim::LookAt({-1.0, 0.0, 0.0001}, {0, 0, 0});
  const Matrix6d cov = m.CovarianceWorld(X_world_camera, {0, 0, 0}, {0, 0, 0}, 30);
  EXPECT_GT(cov(0, 0), 2.0 * cov(1, 1));
  EXPECT_GT(cov(0, 0), 2.0 * cov(2, 2));
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(cov);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

TEST(MeasurementModel, SaveLoadRoundTripAndBrokenFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("nv-mm-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  MeasurementModel m = MeasurementModel::Default();
  m.normalized_covariance(0, 2) = m.normalized_covariance(2, 0) = 1e-6;
  m.detection_n50 = 17.25;
  m.Save(dir / "model.yaml");
  const MeasurementModel back = MeasurementModel::Load(dir / "model.yaml");
  EXPECT_EQ(back.normalized_covariance, m.normalized_covariance);
  EXPECT_EQ(back.detection_n50, m.detection_n50);

  std::ofstream(dir / "bad.yaml") << "format_version: 1\nreference_features: [1\n";
  try {
    (void)MeasurementModel::Load(dir / "bad.yaml");
    ADD_FAILURE() << "broken YAML accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "missing.yaml") << "format_version: 1\n";
  EXPECT_THROW((void)MeasurementModel::Load(dir / "missing.yaml"), ModelError);
  EXPECT_THROW((void)MeasurementModel::Load(dir / "absent.yaml"), ModelError);
  std::filesystem::remove_all(dir);
}

/// Places the measured pose of `s` (camera, distance and features set) at an error drawn
/// from `truth`: e = D u, u ~ N(0, S).
void DrawError(const MeasurementModel& truth, std::mt19937_64& rng, CalibrationSample& s) {
  std::normal_distribution<double> normal;
  const Eigen::LLT<Matrix6d> llt(truth.normalized_covariance);
  Vector6d u;
  for (int k = 0; k < 6; ++k) u(k) = normal(rng);
  const Vector6d e =
      truth.Scales(s.X_world_camera.translation().norm(), s.matched_features).cwiseProduct(llt.matrixL() * u);
  const Eigen::Matrix3d R_wc = s.X_world_camera.rotation();
  s.X_world_object_measured.translation() = R_wc * e.head<3>();
  s.X_world_object_measured.linear() = estimation::RotationMatrixFromRotationVector(R_wc * e.tail<3>());
}

TEST(MeasurementModel, FitRecoversTheGeneratingModel) {
  MeasurementModel truth = MeasurementModel::Default();
  truth.min_translation_sigma_m = 0.0;
  truth.min_rotation_sigma_rad = 0.0;
  truth.normalized_covariance(0, 2) = truth.normalized_covariance(2, 0) = 0.5 * 0.002 * 0.004;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<CalibrationSample> samples;
  for (int i = 0; i < 3000; ++i) {
    CalibrationSample s;
    const double distance = 0.5 + uniform(rng);
    s.X_world_camera = sim::LookAt({distance, 0.1, 0.3}, {0, 0, 0});
    s.visible_features = 100.0 * uniform(rng);
    s.detected = uniform(rng) < truth.DetectionProbability(s.visible_features);
    s.matched_features = std::max(8.0, 0.3 * s.visible_features);
    if (s.detected) DrawError(truth, rng, s);
    samples.push_back(s);
  }
  MeasurementModel base = MeasurementModel::Default();  // without floors: S itself is recovered
  base.min_translation_sigma_m = base.min_rotation_sigma_rad = 0.0;
  const MeasurementModel fit = FitMeasurementModel(samples, base);
  EXPECT_NEAR(fit.feature_exponent, 0.5, 0.051);
  EXPECT_NEAR(fit.consistency_scale, 1.0, 0.02);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(fit.normalized_covariance(k, k), truth.normalized_covariance(k, k),
                0.12 * truth.normalized_covariance(k, k));
  }
  EXPECT_NEAR(fit.normalized_covariance(0, 2), truth.normalized_covariance(0, 2),
              0.3 * truth.normalized_covariance(0, 2));
  EXPECT_NEAR(fit.detection_n50, truth.detection_n50, 6.0);
  EXPECT_NEAR(fit.match_ratio, 0.3, 0.1);
  EXPECT_THROW((void)FitMeasurementModel(std::span(samples).first(5)), ModelError);

  // With the default floors (of the size of these errors) the fit shrinks S so that the
  // model, floors included, is still honest on its data: mean NEES 6.
  const MeasurementModel floored = FitMeasurementModel(samples);
  EXPECT_LT(floored.consistency_scale, 0.95);
  double nees = 0.0;
  int n = 0;
  for (const auto& s : samples) {
    if (!s.detected) continue;
    const Vector6d e = CameraFrameError(s);
    const Matrix6d c = floored.CovarianceCamera(s.X_world_camera.translation().norm(), s.matched_features);
    nees += e.dot(c.ldlt().solve(e));
    ++n;
  }
  EXPECT_NEAR(nees / n, 6.0, 1e-3);
}

// Errors that shrink as 1/n with the features (beta = 1), not 1/sqrt(n): the fit finds it.
TEST(MeasurementModel, FitFindsHowFastTheErrorShrinksWithFeatures) {
  MeasurementModel truth = MeasurementModel::Default();
  truth.min_translation_sigma_m = truth.min_rotation_sigma_rad = 0.0;
  truth.feature_exponent = 1.0;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<CalibrationSample> samples;
  for (int i = 0; i < 2000; ++i) {
    CalibrationSample s;
    s.X_world_camera = sim::LookAt({0.5 + uniform(rng), 0.1, 0.3}, {0, 0, 0});
    s.detected = true;
    s.matched_features = 6.0 + 100.0 * uniform(rng);
    DrawError(truth, rng, s);
    samples.push_back(s);
  }
  MeasurementModel base = MeasurementModel::Default();
  base.min_translation_sigma_m = base.min_rotation_sigma_rad = 0.0;
  EXPECT_NEAR(FitMeasurementModel(samples, base).feature_exponent, 1.0, 0.051);
}

}  // namespace
}  // namespace nextview::perception
