#include "common/estimation/pose.hpp"

#include <gtest/gtest.h>

#include <random>

#include "common/estimation/errors.hpp"
#include "test_util.hpp"

namespace nextview::estimation {
namespace {

using testing::RandomRotationVector;
using testing::RandomUnitVector;

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d Exp(const Eigen::Vector3d& r) { return RotationMatrixFromRotationVector(r); }

TEST(PoseTest, QuaternionRoundTripReturnsTheVectorForAnglesUpToPi) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d r = RandomRotationVector(rng, 0.0, kPi);
    const Eigen::Vector3d back = RotationVectorFromQuaternion(QuaternionFromRotationVector(r));
    EXPECT_LT((back - r).norm(), 1e-12) << r.transpose();
  }
}

TEST(PoseTest, RoundTripOfAnAngleAbovePiReturnsItsDual) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d r = RandomRotationVector(rng, kPi + 1e-6, kTwoPi - 1e-3);
    EXPECT_LT((RotationVectorFromQuaternion(QuaternionFromRotationVector(r)) - DualRotationVector(r)).norm(), 1e-11);
    EXPECT_LT((RotationVectorFromRotationMatrix(Exp(r)) - DualRotationVector(r)).norm(), 1e-11);
  }
}

TEST(PoseTest, MatrixRoundTripIsExactNearZeroAndNearPi) {
  std::mt19937_64 rng(3);
  for (double theta :
       {0.0, 1e-300, 1e-15, 1e-10, 1e-7, 1e-5, 1e-4, 1e-3, 0.5, 2.0, kPi - 1e-4, kPi - 1e-7, kPi - 1e-10}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d r = theta * RandomUnitVector(rng);
      const Eigen::Vector3d back = RotationVectorFromRotationMatrix(Exp(r));
      EXPECT_LT((back - r).norm(), 1e-13 * std::max(theta, 1e-300) + 1e-15) << "theta " << theta;
    }
  }
}

TEST(PoseTest, SmallAngleConversionsMatchTheFirstOrderForm) {
  const Eigen::Vector3d r(1e-9, -2e-9, 3e-9);
  const Eigen::Quaterniond q = QuaternionFromRotationVector(r);
  EXPECT_DOUBLE_EQ(q.w(), 1.0);
  EXPECT_LT((q.vec() - 0.5 * r).norm(), 1e-24);
  Eigen::Matrix3d expected = Eigen::Matrix3d::Identity();
  expected(0, 1) = -r.z();
  expected(0, 2) = r.y();
  expected(1, 0) = r.z();
  expected(1, 2) = -r.x();
  expected(2, 0) = -r.y();
  expected(2, 1) = r.x();
  EXPECT_LT((Exp(r) - expected).cwiseAbs().maxCoeff(), 1e-17);
}

TEST(PoseTest, AngleOfExactlyPiComesBackWithLengthPiAndTheSameRotation) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d r = kPi * RandomUnitVector(rng);
    const Eigen::Vector3d back = RotationVectorFromRotationMatrix(Exp(r));
    EXPECT_NEAR(back.norm(), kPi, 1e-12);
    EXPECT_LT(AngularDistance(r, back), 1e-12);
    // At theta = pi, e and -e are the same rotation: back is r or -r.
    EXPECT_LT(std::min((back - r).norm(), (back + r).norm()), 1e-12);
  }
}

TEST(PoseTest, DualIsTheSameRotationWithComplementaryAngle) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d r = RandomRotationVector(rng, 1e-6, kTwoPi - 1e-6);
    const Eigen::Vector3d dual = DualRotationVector(r);
    EXPECT_NEAR(dual.norm(), kTwoPi - r.norm(), 1e-12);
    EXPECT_LT((Exp(dual) - Exp(r)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((DualRotationVector(dual) - r).norm(), 1e-12);
    EXPECT_LT(r.normalized().dot(dual.normalized()) + 1.0, 1e-12);  // opposite axis
  }
}

TEST(PoseTest, DualJacobianMatchesNumericalDerivativeAndIsAnInvolution) {
  std::mt19937_64 rng(6);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d r = RandomRotationVector(rng, 0.2, kTwoPi - 0.2);
    const Eigen::Matrix3d j = DualRotationVectorJacobian(r);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d dk = h * Eigen::Vector3d::Unit(k);
      const Eigen::Vector3d numeric = (DualRotationVector(r + dk) - DualRotationVector(r - dk)) / (2 * h);
      EXPECT_LT((numeric - j.col(k)).norm(), 1e-7);
    }
    EXPECT_LT((DualRotationVectorJacobian(DualRotationVector(r)) * j - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(PoseTest, SO3JacobiansMatchNumericalDerivatives) {
  std::mt19937_64 rng(7);
  for (double max_angle : {1e-5, 1.0, 3.1}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d r = RandomRotationVector(rng, 0.0, max_angle);
      const Eigen::Matrix3d jr = RightJacobian(r);
      const Eigen::Matrix3d jl_inv = LeftJacobianInverse(r);
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d dk = h * Eigen::Vector3d::Unit(k);
        // exp(r + dr) = exp(r) exp(Jr dr)
        const Eigen::Vector3d right = RotationVectorFromRotationMatrix(Exp(r).transpose() * Exp(r + dk)) / h;
        EXPECT_LT((right - jr.col(k)).norm(), 1e-5);
        // exp(d) exp(r) = exp(r + JlInv d)
        const Eigen::Vector3d left = (RotationVectorFromRotationMatrix(Exp(dk) * Exp(r)) - r) / h;
        EXPECT_LT((left - jl_inv.col(k)).norm(), 1e-4);
      }
      EXPECT_LT((RightJacobianInverse(r) * jr - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    }
  }
}

TEST(PoseTest, AngularDistanceIsTheRelativeRotationAngle) {
  std::mt19937_64 rng(8);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d a = RandomRotationVector(rng, 0.0, kTwoPi);
    const Eigen::Vector3d delta = RandomRotationVector(rng, 0.0, kPi);
    const Eigen::Vector3d b = RotationVectorFromRotationMatrix(Exp(a) * Exp(delta));
    EXPECT_NEAR(AngularDistance(a, b), delta.norm(), 1e-9);
    EXPECT_NEAR(AngularDistance(b, a), delta.norm(), 1e-9);
    EXPECT_NEAR(AngularDistance(a, DualRotationVector(a)), 0.0, 1e-7);
  }
}

TEST(PoseTest, AxesNearEachOthersNegationAtPiAreCloseOrientations) {
  std::mt19937_64 rng(9);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d e = RandomUnitVector(rng);
    const double eps = 1e-3;
    // pi - eps about e and pi - eps about -e differ by 2 eps; raw vectors are 2 pi apart.
    EXPECT_NEAR(AngularDistance((kPi - eps) * e, -(kPi - eps) * e), 2 * eps, 1e-9);
    // Axes 1e-6 rad from exact negation, both at pi: two half turns about axes 1e-6 apart
    // compose to a rotation by 2e-6.
    const Eigen::Vector3d n = e.unitOrthogonal();
    const Eigen::Vector3d f = -(Eigen::AngleAxisd(1e-6, n) * e);
    EXPECT_NEAR(AngularDistance(kPi * e, kPi * f), 2e-6, 1e-12);
  }
}

TEST(PoseTest, SymmetricDistanceIgnoresRotationsInTheSymmetryGroup) {
  std::mt19937_64 rng(10);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d Ra = Exp(RandomRotationVector(rng, 0.0, kPi));
    const Eigen::Vector3d ra = RotationVectorFromRotationMatrix(Ra);
    // Four-fold: a quarter turn plus 0.1 rad is 0.1 rad away.
    const Eigen::Vector3d rb = RotationVectorFromRotationMatrix(Ra * Rz(kPi / 2 + 0.1));
    EXPECT_NEAR(SymmetricAngularDistance(ra, rb, Symmetry::DiscreteZ(4)), 0.1, 1e-9);
    EXPECT_NEAR(SymmetricAngularDistance(ra, rb, Symmetry::None()), kPi / 2 + 0.1, 1e-9);
    // Continuous: any spin about z, then a 0.2 rad tilt: the axes are 0.2 apart.
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Vector3d rc = RotationVectorFromRotationMatrix(Ra * tilt * Rz(2.3));
    EXPECT_NEAR(SymmetricAngularDistance(ra, rc, Symmetry::ContinuousZ()), 0.2, 1e-9);
  }
}

TEST(PoseTest, NearestSymmetricEquivalentIsNoFartherThanAnyGroupElement) {
  std::mt19937_64 rng(11);
  const Symmetry six = Symmetry::DiscreteZ(6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d Ra = Exp(RandomRotationVector(rng, 0.0, kPi));
    const Eigen::Matrix3d Rb = Exp(RandomRotationVector(rng, 0.0, kPi));
    const Eigen::Vector3d ra = RotationVectorFromRotationMatrix(Ra);
    const double best = AngularDistance(ra, RotationVectorFromRotationMatrix(NearestSymmetricEquivalent(Ra, Rb, six)));
    for (int k = 0; k < 6; ++k) {
      const double other = AngularDistance(ra, RotationVectorFromRotationMatrix(Rb * Rz(k * kTwoPi / 6)));
      EXPECT_LE(best, other + 1e-12);
    }
  }
}

TEST(PoseTest, RejectsSymmetryOrderOutOfRange) {
  EXPECT_THROW(Symmetry::DiscreteZ(1), InvalidInput);
  EXPECT_THROW(Symmetry::DiscreteZ(361), InvalidInput);
}

}  // namespace
}  // namespace nextview::estimation
