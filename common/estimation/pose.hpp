#pragma once
/// @file
/// 6D poses as (x, y, z, r1, r2, r3): metres, and r = theta * e the rotation vector
/// (paper III.A). A pose is object -> world (X_world_object). All functions are pure and
/// thread-safe.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace nextview::estimation {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

/// The rigid transform a pose vector stands for (X_a_b from the pose of b in a).
Eigen::Isometry3d IsometryFromPose(const Vector6d& pose);
/// The pose vector of a rigid transform (its rotation vector in [0, pi]).
Vector6d PoseFromIsometry(const Eigen::Isometry3d& X);

/// Pose vector from a translation (m) and a rotation vector (rad).
Vector6d MakePose(const Eigen::Vector3d& p_world_object_m, const Eigen::Vector3d& r_world_object);

/// Unit quaternion of a rotation vector; exact (series) near theta = 0.
Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& r);
/// Rotation vector of a unit quaternion, with theta in [0, pi] (q and -q give the same);
/// atan2-based, so exact near theta = 0 and theta = pi.
/// @pre q is normalised (checked to 1e-6; abort otherwise).
Eigen::Vector3d RotationVectorFromQuaternion(const Eigen::Quaterniond& q);
/// theta = |r| (rad).
inline double RotationAngle(const Eigen::Vector3d& r) { return r.norm(); }
/// Rotation matrix of a rotation vector (any length).
Eigen::Matrix3d RotationMatrixFromRotationVector(const Eigen::Vector3d& r);
/// Rotation vector (theta in [0, pi]) of a rotation matrix, through a Shepperd-style
/// quaternion so that theta near pi keeps full precision.
/// @pre R is orthonormal with det +1 (to about 1e-6).
Eigen::Vector3d RotationVectorFromRotationMatrix(const Eigen::Matrix3d& R);

/// The dual rotation vector (theta -> 2*pi - theta about -e), i.e. r - 2*pi*e: the same
/// rotation written from the other side of the theta = pi sphere.
/// @pre theta > 1e-9 (the dual of the identity has no axis; abort otherwise).
Eigen::Vector3d DualRotationVector(const Eigen::Vector3d& r);
/// d Dual(r) / d r: e e^T + (1 - 2*pi/theta) (I - e e^T). Its own inverse at the dual
/// point, so flipping twice maps a covariance back exactly.
Eigen::Matrix3d DualRotationVectorJacobian(const Eigen::Vector3d& r);

/// Right Jacobian of SO(3): exp(r + dr) = exp(r) exp(Jr(r) dr) to first order.
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& r);
/// Inverse of RightJacobian. @pre theta < 2*pi - 1e-6 (it is singular at 2*pi).
Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& r);
/// Inverse left Jacobian: exp(d) exp(r) = exp(r + JlInv(r) d) to first order.
/// @pre theta < 2*pi - 1e-6.
Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& r);

/// Angle (rad, in [0, pi]) of the rotation taking orientation a to orientation b.
double AngularDistance(const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b);

/// Rotational symmetry of an object class about its own z axis (object frame origin at the
/// geometric centre, z along the symmetry axis).
struct Symmetry {
  enum class Kind { kNone, kContinuousZ, kDiscreteZ };
  Kind kind{Kind::kNone};
  /// n of an n-fold symmetry (kDiscreteZ only): R and R * Rz(2*pi*k/n) look the same.
  int order{1};

  static Symmetry None() { return {}; }
  static Symmetry ContinuousZ() { return {Kind::kContinuousZ, 1}; }
  /// @throws InvalidInput (kInvalidArgument) unless 2 <= n <= 360.
  static Symmetry DiscreteZ(int n);
};

/// The orientation R_b * S, S in the symmetry group of `symmetry`, closest to R_a.
Eigen::Matrix3d NearestSymmetricEquivalent(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                                           const Symmetry& symmetry);
/// Angular distance modulo the object's symmetry: min over S of AngularDistance(a, b * S).
/// For continuous symmetry it is the angle between the two symmetry axes.
double SymmetricAngularDistance(const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b, const Symmetry& symmetry);

}  // namespace nextview::estimation
