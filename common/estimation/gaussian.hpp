#pragma once
/// @file
/// 6D pose Gaussians and class-labelled Gaussian mixtures (paper Eq. 1 and Eq. 2).
///
/// Representation of the mixed state q = (C, phi) (Eq. 2): ONE mixture whose components
/// each carry the class they belong to, with joint weights pi_k = P(C = c_k) w_{k|c_k}
/// that sum to one over all components. Then
///   P(C = c)     = sum of pi_k over the components of class c       (ClassHistogram)
///   p(phi | C=c) = sum over those k of (pi_k / P(c)) N(mu_k, Sigma_k) (ConditionOnClass)
/// so the class histogram is derived, never stored twice, and a look-alike detection is
/// simply one component per plausible class. A plain pose mixture (Eq. 1) is the same type
/// with every class_id equal (functions that do not need classes ignore them).
///
/// All functions are pure; concurrent calls on shared const inputs are safe. Random
/// numbers come only from the generator passed in.

#include <cstdint>
#include <random>
#include <vector>

#include "common/estimation/pose.hpp"

namespace nextview::estimation {

using ClassId = std::uint16_t;

/// A Gaussian over the 6D pose vector (pose.hpp conventions).
struct Gaussian6 {
  Vector6d mean{Vector6d::Zero()};
  Matrix6d covariance{Matrix6d::Identity()};
};

/// One weighted, class-labelled mixture component.
struct MixtureComponent {
  double weight{1.0};
  Gaussian6 gaussian;
  ClassId class_id{0};
};

/// Gaussian mixture over (class, pose) with joint weights; see the file comment.
struct GaussianMixture {
  std::vector<MixtureComponent> components;
};

/// P(C = c) for one class.
struct ClassProbability {
  ClassId class_id{0};
  double probability{0.0};
};

/// Tolerance on sum(weights) == 1 used by Validate.
inline constexpr double kWeightSumTolerance = 1e-6;

/// Checks a Gaussian: finite values, |rotation| <= 2*pi, symmetric (relative 1e-8) and
/// positive-definite covariance.
/// @throws InvalidInput with the matching kind.
void Validate(const Gaussian6& gaussian);
/// Checks a mixture: not empty, every component valid, weights >= 0 summing to one.
/// @throws InvalidInput with the matching kind.
void Validate(const GaussianMixture& mixture);

/// log N(x; mean, covariance). @throws InvalidInput (kNotPositiveDefinite).
double LogDensity(const Gaussian6& gaussian, const Vector6d& x);
/// log of the mixture density at x (log-sum-exp; classes ignored).
/// @throws InvalidInput (kNotPositiveDefinite, kEmptyMixture).
double LogDensity(const GaussianMixture& mixture, const Vector6d& x);
double Density(const GaussianMixture& mixture, const Vector6d& x);

/// One draw from the Gaussian. @throws InvalidInput (kNotPositiveDefinite).
Vector6d Sample(const Gaussian6& gaussian, std::mt19937_64& rng);
/// One draw from the mixture; `class_out`, when given, receives the drawn component's class.
/// @pre the mixture is valid (Validate).
Vector6d Sample(const GaussianMixture& mixture, std::mt19937_64& rng, ClassId* class_out = nullptr);

/// Draws a component index with probability proportional to its weight (`total_weight` is
/// the sum of the weights, passed in so repeated draws need not sum again).
/// @pre the mixture is not empty.
std::size_t PickComponent(const GaussianMixture& mixture, double total_weight, std::mt19937_64& rng);

/// First two moments of a mixture. Rotation parts are first aligned to the working point of
/// the heaviest component (dual flip), so a mixture straddling theta = pi is not averaged
/// across the boundary.
struct Moments {
  Vector6d mean{Vector6d::Zero()};
  Matrix6d covariance{Matrix6d::Zero()};
};
/// @pre the mixture is valid.
Moments ComputeMoments(const GaussianMixture& mixture);

/// Class marginal P(C), sorted by class id.
std::vector<ClassProbability> ClassHistogram(const GaussianMixture& mixture);
/// p(phi | C = c): the components of class c with weights renormalised.
/// @throws InvalidInput (kUnknownClass) when no component has class c, or its mass is 0.
GaussianMixture ConditionOnClass(const GaussianMixture& mixture, ClassId class_id);

/// The same distribution written with the dual rotation vector (paper III.A): mean
/// rotation r -> r - 2*pi*e, covariance pushed through the flip's Jacobian (first order;
/// flipping twice is exact).
/// @pre |rotation| > 1e-9.
Gaussian6 DualGaussian(const Gaussian6& gaussian);
/// Writes the Gaussian with |rotation| <= pi (dual flip when it is longer). For reporting
/// and for producers of measurements; stored states use KeepNearWorkingPoint.
Gaussian6 Canonicalize(const Gaussian6& gaussian);

/// log(2 pi), the constant of every Gaussian log-density.
inline constexpr double kLog2Pi = 1.8378770664093454836;

/// Largest rotation angle a stored state keeps before it is flipped to its dual. Above pi
/// on purpose: a state near theta = pi keeps its working point instead of flipping back
/// and forth across pi (each flip re-linearises its covariance, which made the filter
/// measurably over-confident there); at 4*pi/3 the chart is still well conditioned (a
/// flip scales the tangential spread by 1/2 or 2).
inline constexpr double kMaxStateRotationAngle = 4.0 * kPi / 3.0;
/// Flips to the dual only when |rotation| > kMaxStateRotationAngle.
Gaussian6 KeepNearWorkingPoint(const Gaussian6& gaussian);
/// Re-writes `gaussian` in the chart nearest to the working point `r_working_point`:
/// first (for a symmetric class) the symmetric equivalent orientation nearest to it, then
/// whichever of the rotation vector and its dual is closer. Use before combining two
/// Gaussians (products, merges, Mahalanobis distances).
Gaussian6 AlignToWorkingPoint(const Gaussian6& gaussian, const Eigen::Vector3d& r_working_point,
                              const Symmetry& symmetry = Symmetry::None());

}  // namespace nextview::estimation
