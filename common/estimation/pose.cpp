#include "common/estimation/pose.hpp"

#include <cmath>
#include <string>

#include "common/estimation/check.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::estimation {
namespace {

// Below this angle the closed forms lose digits; their Taylor series are exact to double
// precision there (the next term is below 1e-16 relative).
constexpr double kSeriesAngle = 1e-4;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d k;
  k << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return k;
}

Eigen::Matrix3d Rz(double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Right-Jacobian inverse coefficient 1/theta^2 - (1 + cos) / (2 theta sin).
double JacobianInverseCoefficient(double theta) {
  NEXTVIEW_EST_CHECK(theta < kTwoPi - 1e-6, "SO(3) Jacobian inverse is singular at theta = 2*pi");
  if (theta < kSeriesAngle) return 1.0 / 12.0 + theta * theta / 720.0;
  return 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
}

}  // namespace

Vector6d MakePose(const Eigen::Vector3d& p_world_object_m, const Eigen::Vector3d& r_world_object) {
  Vector6d pose;
  pose << p_world_object_m, r_world_object;
  return pose;
}

Eigen::Isometry3d IsometryFromPose(const Vector6d& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotationMatrixFromRotationVector(pose.tail<3>());
  X.translation() = pose.head<3>();
  return X;
}

Vector6d PoseFromIsometry(const Eigen::Isometry3d& X) {
  return MakePose(X.translation(), RotationVectorFromRotationMatrix(X.linear()));
}

Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  const double half = 0.5 * theta;
  const double theta2 = theta * theta;
  const double s = theta < kSeriesAngle ? 0.5 - theta2 / 48.0 + theta2 * theta2 / 3840.0 : std::sin(half) / theta;
  const Eigen::Vector3d v = s * r;
  return Eigen::Quaterniond(std::cos(half), v.x(), v.y(), v.z());
}

Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q_in) {
  NEXTVIEW_EST_CHECK(std::abs(q_in.squaredNorm() - 1.0) < 2e-6, "quaternion is not normalised");
  // q and -q are the same rotation; w >= 0 picks theta in [0, pi].
  const double sign = q_in.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * q_in.w();
  const Eigen::Vector3d v = sign * q_in.vec();
  const double n = v.norm();
  if (n < 1e-8) {
    // theta / n = 2 atan2(n, w) / n = (2 / w) (1 - n^2 / (3 w^2)) + O(n^4); w ~ 1 here.
    return (2.0 / w) * (1.0 - n * n / (3.0 * w * w)) * v;
  }
  return (2.0 * std::atan2(n, w) / n) * v;
}

Eigen::Matrix3d RotationMatrixFromRotationVector(const Eigen::Vector3d& r) {
  return QuaternionFromRotationVector(r).toRotationMatrix();
}

Eigen::Vector3d RotationVectorFromRotationMatrix(const Eigen::Matrix3d& R) {
  // Eigen's matrix -> quaternion picks the largest of w, x, y, z to divide by (Shepperd),
  // which keeps full precision at theta = pi where w -> 0.
  Eigen::Quaterniond q(R);
  q.normalize();
  return RotationVectorFromQuaternion(q);
}

Eigen::Vector3d DualRotationVector(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  NEXTVIEW_EST_CHECK(theta > 1e-9, "the dual of the identity rotation vector has no axis");
  return (1.0 - kTwoPi / theta) * r;
}

Eigen::Matrix3d DualRotationVectorJacobian(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  NEXTVIEW_EST_CHECK(theta > 1e-9, "the dual of the identity rotation vector has no axis");
  const Eigen::Vector3d e = r / theta;
  const Eigen::Matrix3d radial = e * e.transpose();
  return radial + (1.0 - kTwoPi / theta) * (Eigen::Matrix3d::Identity() - radial);
}

Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  const double theta2 = theta * theta;
  double a = 0.0;
  double b = 0.0;
  if (theta < kSeriesAngle) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d k = Skew(r);
  return Eigen::Matrix3d::Identity() - a * k + b * k * k;
}

Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& r) {
  const Eigen::Matrix3d k = Skew(r);
  return Eigen::Matrix3d::Identity() + 0.5 * k + JacobianInverseCoefficient(r.norm()) * k * k;
}

Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& r) {
  const Eigen::Matrix3d k = Skew(r);
  return Eigen::Matrix3d::Identity() - 0.5 * k + JacobianInverseCoefficient(r.norm()) * k * k;
}

double AngularDistance(const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b) {
  const Eigen::Quaterniond q = QuaternionFromRotationVector(r_a).conjugate() * QuaternionFromRotationVector(r_b);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

Symmetry Symmetry::DiscreteZ(int n) {
  if (n < 2 || n > 360) {
    throw InvalidInput(InvalidInputKind::kInvalidArgument,
                       "symmetry order " + std::to_string(n) + " is outside [2, 360]");
  }
  return {Kind::kDiscreteZ, n};
}

Eigen::Matrix3d NearestSymmetricEquivalent(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                                           const Symmetry& symmetry) {
  if (symmetry.kind == Symmetry::Kind::kNone) return R_b;
  // trace(R_a^T R_b Rz(alpha)) = A cos(alpha) + B sin(alpha) + const is largest at
  // alpha* = atan2(B, A); the rotation angle is smallest where the trace is largest.
  const Eigen::Matrix3d m = R_a.transpose() * R_b;
  const double alpha_star = std::atan2(m(0, 1) - m(1, 0), m(0, 0) + m(1, 1));
  if (symmetry.kind == Symmetry::Kind::kContinuousZ) return R_b * Rz(alpha_star);
  NEXTVIEW_EST_CHECK(symmetry.order >= 2, "discrete symmetry needs order >= 2");
  const double step = kTwoPi / symmetry.order;
  return R_b * Rz(step * std::round(alpha_star / step));
}

double SymmetricAngularDistance(const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b, const Symmetry& symmetry) {
  const Eigen::Matrix3d R_a = RotationMatrixFromRotationVector(r_a);
  const Eigen::Matrix3d R_b = NearestSymmetricEquivalent(R_a, RotationMatrixFromRotationVector(r_b), symmetry);
  return RotationVectorFromRotationMatrix(R_a.transpose() * R_b).norm();
}

}  // namespace nextview::estimation
