#include "common/estimation/update.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "common/estimation/errors.hpp"
#include "common/estimation/pose.hpp"
#include "test_util.hpp"

namespace nextview::estimation {
namespace {

using testing::DiagonalCovariance;
using testing::RandomCovariance;
using testing::RandomGaussian;
using testing::SingleComponent;

// Wilson-Hilferty approximation of the chi^2 quantile with k dof (accurate to ~1e-3 for large k).
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

TEST(UpdateTest, ProductOfTwoGaussiansEqualsTheClosedForm) {
  std::mt19937_64 rng(31);
  for (int i = 0; i < 100; ++i) {
    const Gaussian6 a = RandomGaussian(rng, 0.02, 0.1);
    Gaussian6 b = RandomGaussian(rng, 0.02, 0.1);
    b.mean = a.mean + 0.5 * (b.mean - a.mean) * 0.1;
    const GaussianProduct p = Multiply(a, b);
    const Matrix6d ia = a.covariance.inverse();
    const Matrix6d ib = b.covariance.inverse();
    const Matrix6d cov = (ia + ib).inverse();
    const Vector6d mean = cov * (ia * a.mean + ib * b.mean);
    Gaussian6 sum;
    sum.mean = b.mean;
    sum.covariance = a.covariance + b.covariance;
    EXPECT_LT((p.posterior.mean - mean).norm(), 1e-10);
    EXPECT_LT((p.posterior.covariance - cov).norm(), 1e-8 * cov.norm());
    EXPECT_NEAR(p.log_normalizer, LogDensity(sum, a.mean), 1e-8);
  }
}

// Posterior moments by self-normalised importance sampling from the prior.
Moments ImportanceSamplingPosterior(const GaussianMixture& prior, const GaussianMixture& likelihood, int n,
                                    std::mt19937_64& rng) {
  std::vector<Vector6d> xs(n);
  std::vector<double> ws(n);
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    xs[i] = Sample(prior, rng);
    ws[i] = Density(likelihood, xs[i]);
    total += ws[i];
  }
  Moments m;
  for (int i = 0; i < n; ++i) m.mean += ws[i] / total * xs[i];
  for (int i = 0; i < n; ++i) {
    const Vector6d d = xs[i] - m.mean;
    m.covariance += ws[i] / total * d * d.transpose();
  }
  return m;
}

TEST(UpdateTest, MixturePosteriorMomentsMatchImportanceSampling) {
  std::mt19937_64 rng(32);
  const Eigen::Vector3d base_rotation(0.4, -0.3, 0.6);
  GaussianMixture prior;
  for (int k = 0; k < 3; ++k) {
    Gaussian6 g;
    g.mean << 0.01 * k, -0.01 * k, 0.005 * k, base_rotation + Eigen::Vector3d(0.05 * k, 0.0, -0.04 * k);
    g.covariance = RandomCovariance(rng, 0.02, 0.12);
    prior.components.push_back({k == 0 ? 0.5 : 0.25, g, 4});
  }
  GaussianMixture likelihood;
  for (int k = 0; k < 2; ++k) {
    Gaussian6 g;
    g.mean << 0.015 - 0.01 * k, 0.0, 0.01, base_rotation + Eigen::Vector3d(0.0, 0.06 * k, 0.02);
    g.covariance = RandomCovariance(rng, 0.015, 0.09);
    likelihood.components.push_back({k == 0 ? 0.6 : 0.4, g, 4});
  }
  const EstimationConfig config;
  const Moments exact = ComputeMoments(BayesUpdate(prior, likelihood, config));
  const Moments sampled = ImportanceSamplingPosterior(prior, likelihood, 200000, rng);
  for (int i = 0; i < 6; ++i) {
    const double sigma = std::sqrt(exact.covariance(i, i));
    EXPECT_NEAR(sampled.mean(i), exact.mean(i), 0.03 * sigma) << i;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(sampled.covariance(i, j), exact.covariance(i, j),
                  0.05 * std::sqrt(exact.covariance(i, i) * exact.covariance(j, j)))
          << i << "," << j;
    }
  }
}

TEST(UpdateTest, MeasurementWrittenWithTheDualRotationGivesTheSamePosterior) {
  std::mt19937_64 rng(33);
  EstimationConfig config;
  config.pose_outlier_probability = 0.0;  // Eq. 7's product alone (no outlier modes to compare)
  for (double angle : {0.5, 2.0, 3.0, kPi - 1e-3}) {
    for (int i = 0; i < 20; ++i) {
      Gaussian6 prior_g = RandomGaussian(rng, 0.02, 0.1);
      prior_g.mean.tail<3>() = angle * testing::RandomUnitVector(rng);
      Gaussian6 meas = prior_g;
      meas.mean.head<3>() += Eigen::Vector3d(0.005, -0.003, 0.002);
      meas.mean.tail<3>() =
          RotationVectorFromRotationMatrix(RotationMatrixFromRotationVector(prior_g.mean.tail<3>()) *
                                           RotationMatrixFromRotationVector(Eigen::Vector3d(0.02, 0.01, -0.03)));
      meas.covariance = RandomCovariance(rng, 0.01, 0.05);
      const GaussianMixture prior = SingleComponent(prior_g, 2);
      const GaussianMixture plain = BayesUpdate(prior, SingleComponent(meas, 2), config);
      const GaussianMixture dual = BayesUpdate(prior, SingleComponent(DualGaussian(meas), 2), config);
      ASSERT_EQ(plain.components.size(), 1u);
      ASSERT_EQ(dual.components.size(), 1u);
      const Gaussian6& a = plain.components[0].gaussian;
      const Gaussian6& b = dual.components[0].gaussian;
      EXPECT_LT(AngularDistance(a.mean.tail<3>(), b.mean.tail<3>()), 1e-9) << angle;
      EXPECT_LT((a.mean.head<3>() - b.mean.head<3>()).norm(), 1e-12);
      const Gaussian6 b_aligned = AlignToWorkingPoint(b, a.mean.tail<3>());
      EXPECT_LT((a.covariance - b_aligned.covariance).norm(), 1e-8 * a.covariance.norm());
    }
  }
}

/// A tight pose with yaw `yaw_rad` at (x, 0, 0.05): what a good fit of a non-symmetric object gives.
Gaussian6 TightPose(double x_m, double yaw_rad) {
  Gaussian6 g;
  g.mean << x_m, 0.0, 0.05, 0.0, 0.0, yaw_rad;
  g.covariance = Matrix6d::Zero();
  g.covariance.diagonal() << 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4;  // 1 mm, 0.01 rad
  return g;
}

TEST(UpdateTest, AConsistentMeasurementIsFusedAsByEquation7Alone) {
  EstimationConfig paper;
  paper.pose_outlier_probability = 0.0;
  const EstimationConfig robust;  // the default keeps outlier modes
  ASSERT_GT(robust.pose_outlier_probability, 0.0);
  ObjectHypothesis prior;
  prior.instance_id = 1;
  prior.belief = SingleComponent(TightPose(0.0, 0.3), 2);
  Detection detection;
  detection.likelihood = SingleComponent(TightPose(0.002, 0.31), 2);
  const ObjectHypothesis a = UpdateHypothesis(prior, detection, paper);
  const ObjectHypothesis b = UpdateHypothesis(prior, detection, robust);
  ASSERT_EQ(a.belief.components.size(), 1u);
  ASSERT_EQ(b.belief.components.size(), 1u);  // the outlier modes weigh ~1e-10: pruned
  EXPECT_LT((a.belief.components[0].gaussian.mean - b.belief.components[0].gaussian.mean).norm(), 1e-12);
}

TEST(UpdateTest, ContradictingPosesStayTwoModesForTheNextViewToDecide) {
  EstimationConfig paper;
  paper.pose_outlier_probability = 0.0;
  const EstimationConfig robust;
  ObjectHypothesis prior;  // a flipped fit: 3 rad off in yaw, overconfident
  prior.instance_id = 1;
  prior.belief = SingleComponent(TightPose(0.0, 0.2 + 3.0), 2);
  Detection right;
  right.likelihood = SingleComponent(TightPose(0.001, 0.2), 2);
  // Eq. 7 alone averages them: one pose, wrong for both (about 1.5 rad from each).
  const ObjectHypothesis averaged = UpdateHypothesis(prior, right, paper);
  ASSERT_EQ(averaged.belief.components.size(), 1u);
  const double averaged_yaw = averaged.belief.components[0].gaussian.mean(5);
  EXPECT_GT(std::abs(averaged_yaw - 0.2), 0.5);
  EXPECT_GT(std::abs(averaged_yaw - 3.2), 0.5);
  // Robust: both poses survive unchanged, about equally likely.
  const ObjectHypothesis two = UpdateHypothesis(prior, right, robust);
  ASSERT_EQ(two.belief.components.size(), 2u);
  std::vector<double> yaws;
  for (const auto& c : two.belief.components) {
    EXPECT_NEAR(c.weight, 0.5, 1e-6);
    EXPECT_EQ(c.class_id, 2u);
    yaws.push_back(c.gaussian.mean(5));
  }
  std::sort(yaws.begin(), yaws.end());
  EXPECT_NEAR(yaws[0], 0.2, 1e-9);
  EXPECT_NEAR(yaws[1], 3.2, 1e-9);
  // The next view agrees with one of them: that mode takes (nearly) all the weight.
  Detection again = right;
  again.likelihood.components[0].gaussian.mean(0) = 0.0015;
  const ObjectHypothesis decided = UpdateHypothesis(two, again, robust);
  double weight_near_right = 0.0;
  for (const auto& c : decided.belief.components)
    if (std::abs(c.gaussian.mean(5) - 0.2) < 0.05) weight_near_right += c.weight;
  EXPECT_GT(weight_near_right, 0.999);
}

TEST(UpdateTest, FusionAcrossThePiBoundaryLandsBetweenTheTwoOrientations) {
  const Eigen::Vector3d e = Eigen::Vector3d(0.0, 0.6, 0.8);
  Gaussian6 prior_g;
  prior_g.mean << 0, 0, 0, (kPi - 0.02) * e;
  prior_g.covariance = DiagonalCovariance(0.01, 0.05);
  Gaussian6 meas = prior_g;
  meas.mean.tail<3>() = -(kPi - 0.02) * e;  // the same axis line, 0.04 rad away through pi
  const GaussianMixture post = BayesUpdate(SingleComponent(prior_g), SingleComponent(meas), EstimationConfig{});
  const Eigen::Vector3d r = post.components[0].gaussian.mean.tail<3>();
  EXPECT_NEAR(AngularDistance(r, prior_g.mean.tail<3>()), 0.02, 1e-6);
  EXPECT_NEAR(AngularDistance(r, meas.mean.tail<3>()), 0.02, 1e-6);
  EXPECT_LE(r.norm(), kMaxStateRotationAngle);
}

TEST(UpdateTest, ClassHistogramIsPriorTimesClassLikelihoodWhenPosesAgree) {
  std::mt19937_64 rng(34);
  const Gaussian6 g = RandomGaussian(rng, 0.02, 0.1);
  Gaussian6 m = g;
  m.covariance = RandomCovariance(rng, 0.01, 0.05);
  GaussianMixture prior;
  prior.components = {{0.3, g, 1}, {0.7, g, 2}};
  GaussianMixture likelihood;
  likelihood.components = {{0.8, m, 1}, {0.2, m, 2}};
  const auto histogram = ClassHistogram(BayesUpdate(prior, likelihood, EstimationConfig{}));
  ASSERT_EQ(histogram.size(), 2u);
  const double p1 = 0.3 * 0.8 / (0.3 * 0.8 + 0.7 * 0.2);
  EXPECT_NEAR(histogram[0].probability, p1, 1e-12);
  EXPECT_NEAR(histogram[1].probability, 1 - p1, 1e-12);
}

TEST(UpdateTest, LookAlikeDetectionKeepsOnePoseComponentPerPlausibleClass) {
  std::mt19937_64 rng(35);
  Detection detection;
  const Gaussian6 g = RandomGaussian(rng, 0.01, 0.05);
  detection.likelihood.components = {{0.55, g, 11}, {0.45, g, 12}};
  const ObjectHypothesis h = NewHypothesis(5, detection, EstimationConfig{});
  EXPECT_EQ(h.instance_id, 5u);
  EXPECT_EQ(h.observations, 1u);
  ASSERT_EQ(h.belief.components.size(), 2u);
  const auto histogram = ClassHistogram(h.belief);
  EXPECT_NEAR(histogram[0].probability, 0.55, 1e-12);
  EXPECT_NEAR(histogram[1].probability, 0.45, 1e-12);
}

TEST(UpdateTest, CrossClassFusionKeepsBothClassesAtTheOpenWorldRatio) {
  std::mt19937_64 rng(36);
  EstimationConfig config;
  config.unseen_class_prior = 0.02;
  config.class_confusion_probability = 0.01;
  const Gaussian6 g = RandomGaussian(rng, 0.01, 0.05);
  const GaussianMixture post = BayesUpdate(SingleComponent(g, 1), SingleComponent(g, 2), config);
  const auto histogram = ClassHistogram(post);
  ASSERT_EQ(histogram.size(), 2u);
  EXPECT_NEAR(histogram[0].probability, 1.0 / 3.0, 1e-12);  // rho : eta = 1 : 2
  EXPECT_NEAR(histogram[1].probability, 2.0 / 3.0, 1e-12);
  config.unseen_class_prior = 0.0;
  config.class_confusion_probability = 0.0;
  try {
    BayesUpdate(SingleComponent(g, 1), SingleComponent(g, 2), config);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), InvalidInputKind::kIncompatible);
  }
}

TEST(UpdateTest, TransitionAddsThePaperNoiseAboutWorldZ) {
  const EstimationConfig config;
  const TransitionModel model = TransitionModel::FromConfig(config);
  EXPECT_NO_THROW(Validate(model));
  Gaussian6 g;
  g.mean << 0.1, 0.2, 0.3, 0.0, 0.0, 0.0;
  g.covariance = DiagonalCovariance(0.01, 0.05);
  const GaussianMixture out = TransitionUpdate(SingleComponent(g), model);
  Matrix6d added = out.components[0].gaussian.covariance - g.covariance;
  Vector6d expected;
  expected << 0.0168 * 0.0168, 0.0168 * 0.0168, 0, 0, 0, 0.019 * 0.019;
  EXPECT_LT((added - Matrix6d(expected.asDiagonal())).norm(), 1e-15);
  EXPECT_EQ(out.components[0].gaussian.mean, g.mean);

  // At a tilted orientation the rotation noise is still about world z.
  g.mean.tail<3>() = Eigen::Vector3d(1.0, 0.5, -0.7);
  const Matrix6d added_tilted =
      TransitionUpdate(SingleComponent(g), model).components[0].gaussian.covariance - g.covariance;
  const double d = 1e-7;
  const Eigen::Vector3d r = g.mean.tail<3>();
  const Eigen::Vector3d column =
      (RotationVectorFromRotationMatrix(RotationMatrixFromRotationVector(d * Eigen::Vector3d::UnitZ()) *
                                        RotationMatrixFromRotationVector(r)) -
       r) /
      d;
  const Eigen::Matrix3d expected_rot = 0.019 * 0.019 * column * column.transpose();
  EXPECT_LT((added_tilted.bottomRightCorner<3, 3>() - expected_rot).norm(), 1e-6 * expected_rot.norm());
}

TEST(UpdateTest, TransitionShiftsTheMeanAndRejectsABadModel) {
  TransitionModel model;
  model.mean_shift << 0.05, -0.02, 0.0, 0.0, 0.0, 0.0;
  Gaussian6 g;
  const GaussianMixture out = TransitionUpdate(SingleComponent(g), model);
  EXPECT_LT((out.components[0].gaussian.mean - model.mean_shift).norm(), 1e-15);
  model.noise_covariance(0, 0) = -1.0;
  EXPECT_THROW(Validate(model), InvalidInput);
  model.noise_covariance(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Validate(model), InvalidInput);
}

// Repeated fusion of a static object's noisy measurements with the true noise model.
// Measurements are drawn in the truth's rotation-vector chart; with `canonical` the
// recognizer reports them with |r| <= pi, so near theta = pi about half of them arrive as
// duals and must be flipped back by the working-point alignment. Returns the average NEES
// of the final estimate over 1000 trials.
double AverageNees(double true_angle, std::uint64_t seed, bool canonical) {
  std::mt19937_64 rng(seed);
  const EstimationConfig config;
  const int trials = 1000;
  const int measurements = 10;
  double nees_sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    Vector6d truth;
    truth << 0.1, -0.2, 0.05, true_angle * testing::RandomUnitVector(rng);
    const Matrix6d noise = RandomCovariance(rng, 0.008, 0.05);
    const Eigen::LLT<Matrix6d> llt(noise);
    std::normal_distribution<double> normal(0.0, 1.0);
    ObjectHypothesis h;
    for (int k = 0; k < measurements; ++k) {
      Vector6d n;
      for (int i = 0; i < 6; ++i) n(i) = normal(rng);
      Detection d;
      Gaussian6 z;
      z.mean = truth + llt.matrixL() * n;
      z.covariance = noise;
      d.likelihood = SingleComponent(canonical ? Canonicalize(z) : z, 3);
      h = k == 0 ? NewHypothesis(1, d, config) : UpdateHypothesis(h, d, config);
    }
    EXPECT_EQ(h.belief.components.size(), 1u);
    const Gaussian6 estimate = AlignToWorkingPoint(h.belief.components[0].gaussian, truth.tail<3>());
    const Vector6d error = estimate.mean - truth;
    nees_sum += error.dot(estimate.covariance.ldlt().solve(error));
  }
  return nees_sum / trials;
}

// 95% interval of the average of 1000 independent chi^2(6) values.
void ExpectInsideNeesInterval(double mean_nees) {
  const double trials = 1000.0;
  const double k = 6.0 * trials;
  EXPECT_GT(mean_nees, ChiSquareQuantile(k, -1.959964) / trials);
  EXPECT_LT(mean_nees, ChiSquareQuantile(k, 1.959964) / trials);
}

TEST(UpdateTest, RepeatedFusionIsConsistentAwayFromPi) { ExpectInsideNeesInterval(AverageNees(1.2, 37, true)); }
TEST(UpdateTest, RepeatedFusionIsConsistentNearPiWithDualFlips) {
  ExpectInsideNeesInterval(AverageNees(3.1, 100, true));
}

// Paired check, far more sensitive than the interval: the same draws near pi, reported in
// the truth's chart (no flips, so exactly linear) or canonicalised (flips). The flips'
// first-order covariance mapping may cost at most 1% NEES (measured: about +0.4%).
TEST(UpdateTest, DualFlipsNearPiChangeTheNeesByLessThanOnePercent) {
  for (std::uint64_t seed : {38u, 39u, 40u}) {
    const double linear = AverageNees(3.1, seed, false);
    const double flipped = AverageNees(3.1, seed, true);
    EXPECT_NEAR(flipped, linear, 0.01 * linear) << seed;
  }
}

}  // namespace
}  // namespace nextview::estimation
