#include "common/estimation/gaussian.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "common/estimation/errors.hpp"
#include "test_util.hpp"

namespace nextview::estimation {
namespace {

using testing::DiagonalCovariance;
using testing::RandomGaussian;
using testing::SingleComponent;

InvalidInputKind KindOf(const GaussianMixture& m) {
  try {
    Validate(m);
  } catch (const InvalidInput& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no InvalidInput thrown";
  return InvalidInputKind::kInvalidArgument;
}

TEST(GaussianTest, LogDensityMatchesTheClosedFormForADiagonalCovariance) {
  Gaussian6 g;
  g.mean << 0.1, 0.2, 0.3, 0.1, 0.0, 0.2;
  g.covariance = DiagonalCovariance(0.01, 0.1);
  Vector6d x = g.mean;
  x(0) += 0.01;
  x(4) += 0.2;
  const double expected = -0.5 * (1.0 + 4.0) - 0.5 * std::log(std::pow(2 * kPi, 6) * 1e-12 * 1e-6);
  EXPECT_NEAR(LogDensity(g, x), expected, 1e-10);
  EXPECT_NEAR(LogDensity(SingleComponent(g), x), expected, 1e-10);
}

TEST(GaussianTest, SampleMomentsMatchComputedMixtureMoments) {
  std::mt19937_64 rng(21);
  GaussianMixture m;
  m.components.push_back({0.3, RandomGaussian(rng, 0.02, 0.1), 0});
  m.components.push_back({0.7, RandomGaussian(rng, 0.03, 0.05), 0});
  m.components[1].gaussian.mean.tail<3>() = m.components[0].gaussian.mean.tail<3>() + Eigen::Vector3d(0.1, 0, 0);
  const Moments moments = ComputeMoments(m);
  const int n = 100000;
  Vector6d sum = Vector6d::Zero();
  Matrix6d sum_sq = Matrix6d::Zero();
  for (int i = 0; i < n; ++i) {
    const Vector6d x = Sample(m, rng);
    sum += x;
    sum_sq += x * x.transpose();
  }
  const Vector6d mean = sum / n;
  const Matrix6d cov = sum_sq / n - mean * mean.transpose();
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(mean(i), moments.mean(i), 5.0 * std::sqrt(moments.covariance(i, i) / n));
    for (int j = 0; j < 6; ++j) {
      const double scale = std::sqrt(moments.covariance(i, i) * moments.covariance(j, j));
      EXPECT_NEAR(cov(i, j), moments.covariance(i, j), 0.03 * scale);
    }
  }
}

TEST(GaussianTest, MomentsOfComponentsStraddlingPiAreNotAveragedAcrossTheBoundary) {
  const Eigen::Vector3d e = Eigen::Vector3d(1, 2, 2).normalized();
  GaussianMixture m;
  Gaussian6 a;
  a.mean << 0, 0, 0, (kPi - 0.05) * e;
  a.covariance = DiagonalCovariance(0.01, 0.02);
  Gaussian6 b = a;
  b.mean.tail<3>() = -(kPi - 0.05) * e;  // 0.1 rad from a, raw vector 2 pi - 0.1 away
  m.components = {{0.5, a, 0}, {0.5, b, 0}};
  const Moments moments = ComputeMoments(m);
  EXPECT_NEAR(AngularDistance(moments.mean.tail<3>(), kPi * e), 0.0, 1e-9);
  // Spread along the axis is about 0.05^2 plus the component variance, not ~pi^2.
  EXPECT_LT((moments.covariance.bottomRightCorner<3, 3>().trace()), 3 * 0.02 * 0.02 + 0.06 * 0.06);
}

TEST(GaussianTest, ClassHistogramAndConditioningFollowEquationTwo) {
  std::mt19937_64 rng(22);
  GaussianMixture m;
  m.components = {{0.2, RandomGaussian(rng, 0.01, 0.1), 7},
                  {0.5, RandomGaussian(rng, 0.01, 0.1), 3},
                  {0.3, RandomGaussian(rng, 0.01, 0.1), 7}};
  const auto histogram = ClassHistogram(m);
  ASSERT_EQ(histogram.size(), 2u);
  EXPECT_EQ(histogram[0].class_id, 3);
  EXPECT_NEAR(histogram[0].probability, 0.5, 1e-15);
  EXPECT_EQ(histogram[1].class_id, 7);
  EXPECT_NEAR(histogram[1].probability, 0.5, 1e-15);
  const GaussianMixture given7 = ConditionOnClass(m, 7);
  ASSERT_EQ(given7.components.size(), 2u);
  EXPECT_NEAR(given7.components[0].weight, 0.4, 1e-15);
  EXPECT_NEAR(given7.components[1].weight, 0.6, 1e-15);
  try {
    ConditionOnClass(m, 9);
    ADD_FAILURE() << "no throw";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.kind(), InvalidInputKind::kUnknownClass);
  }
}

TEST(GaussianTest, DualGaussianFlippedTwiceIsTheOriginal) {
  std::mt19937_64 rng(23);
  for (int i = 0; i < 100; ++i) {
    const Gaussian6 g = RandomGaussian(rng, 0.02, 0.1, 3.0);
    const Gaussian6 twice = DualGaussian(DualGaussian(g));
    EXPECT_LT((twice.mean - g.mean).norm(), 1e-12);
    EXPECT_LT((twice.covariance - g.covariance).norm(), 1e-12 * g.covariance.norm());
    EXPECT_LT(AngularDistance(DualGaussian(g).mean.tail<3>(), g.mean.tail<3>()), 1e-9);
  }
}

TEST(GaussianTest, AlignmentPicksTheDualOnlyWhenItIsCloserToTheWorkingPoint) {
  const Eigen::Vector3d e = Eigen::Vector3d::UnitX();
  Gaussian6 g;
  g.mean << 0, 0, 0, -(kPi - 0.1) * e;
  g.covariance = DiagonalCovariance(0.01, 0.05);
  const Gaussian6 near_pi = AlignToWorkingPoint(g, (kPi - 0.1) * e);
  EXPECT_NEAR((near_pi.mean.tail<3>() - (kPi + 0.1) * e).norm(), 0.0, 1e-12);
  const Gaussian6 near_zero = AlignToWorkingPoint(g, -0.5 * e);
  EXPECT_EQ(near_zero.mean, g.mean);
  EXPECT_LT((Canonicalize(near_pi).mean - g.mean).norm(), 1e-12);
}

TEST(GaussianTest, SymmetricAlignmentMovesAQuarterTurnOntoTheWorkingPoint) {
  const Eigen::Vector3d working = Eigen::Vector3d(0.3, -0.2, 0.5);
  const Eigen::Matrix3d R = RotationMatrixFromRotationVector(working) *
                            Eigen::AngleAxisd(kPi / 2 + 0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Gaussian6 g;
  g.mean << 0.1, 0.1, 0.1, RotationVectorFromRotationMatrix(R);
  g.covariance = DiagonalCovariance(0.01, 0.05);
  const Gaussian6 aligned = AlignToWorkingPoint(g, working, Symmetry::DiscreteZ(4));
  EXPECT_NEAR(AngularDistance(aligned.mean.tail<3>(), working), 0.02, 1e-9);
  EXPECT_EQ(aligned.mean.head<3>(), g.mean.head<3>());
  // The covariance follows the chart change f(r) = log(exp(r) Rz(-pi/2)) to first order.
  const Eigen::Matrix3d S = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d r = g.mean.tail<3>();
  Eigen::Matrix3d j;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d dk = h * Eigen::Vector3d::Unit(k);
    j.col(k) = (RotationVectorFromRotationMatrix(RotationMatrixFromRotationVector(r + dk) * S) -
                RotationVectorFromRotationMatrix(RotationMatrixFromRotationVector(r - dk) * S)) /
               (2 * h);
  }
  const Eigen::Matrix3d expected = j * g.covariance.bottomRightCorner<3, 3>() * j.transpose();
  EXPECT_LT((aligned.covariance.bottomRightCorner<3, 3>() - expected).norm(), 1e-7 * expected.norm());
}

TEST(GaussianTest, ValidateRejectsEachKindOfBadInputWithItsKind) {
  std::mt19937_64 rng(24);
  const Gaussian6 good = RandomGaussian(rng, 0.01, 0.1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  GaussianMixture m = SingleComponent(good);
  EXPECT_NO_THROW(Validate(m));

  m = SingleComponent(good);
  m.components[0].gaussian.mean(2) = nan;
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNonFinite);
  m = SingleComponent(good);
  m.components[0].gaussian.covariance(3, 3) = inf;
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNonFinite);
  m = SingleComponent(good);
  m.components[0].weight = nan;
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNonFinite);

  m = SingleComponent(good);
  m.components[0].gaussian.covariance(0, 1) += 1e-5;
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNotSymmetric);

  m = SingleComponent(good);
  m.components[0].gaussian.covariance(4, 4) = -1e-4;
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNotPositiveDefinite);
  m = SingleComponent(good);
  m.components[0].gaussian.covariance = Matrix6d::Zero();
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNotPositiveDefinite);
  m = SingleComponent(good);
  m.components[0].gaussian.covariance.row(1) = m.components[0].gaussian.covariance.row(0);
  m.components[0].gaussian.covariance.col(1) = m.components[0].gaussian.covariance.col(0);
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNotPositiveDefinite);  // singular

  m.components = {{1.2, good, 0}, {-0.2, good, 0}};
  EXPECT_EQ(KindOf(m), InvalidInputKind::kNegativeWeight);
  m.components = {{0.5, good, 0}, {0.4, good, 0}};
  EXPECT_EQ(KindOf(m), InvalidInputKind::kWeightsNotNormalized);
  m.components.clear();
  EXPECT_EQ(KindOf(m), InvalidInputKind::kEmptyMixture);

  m = SingleComponent(good);
  m.components[0].gaussian.mean.tail<3>() = Eigen::Vector3d(7.0, 0.0, 0.0);
  EXPECT_EQ(KindOf(m), InvalidInputKind::kRotationOutOfRange);
}

TEST(GaussianTest, DensityOfAnEmptyMixtureThrowsInsteadOfReturningGarbage) {
  EXPECT_THROW(LogDensity(GaussianMixture{}, Vector6d::Zero()), InvalidInput);
  Gaussian6 bad;
  bad.covariance = -Matrix6d::Identity();
  EXPECT_THROW(LogDensity(bad, Vector6d::Zero()), InvalidInput);
  std::mt19937_64 rng(25);
  EXPECT_THROW(Sample(bad, rng), InvalidInput);
}

}  // namespace
}  // namespace nextview::estimation
