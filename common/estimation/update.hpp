#pragma once
/// @file
/// Bayes measurement update (paper Eq. 7) and transition update (Eq. 14).
///
/// Measurement update of a prior joint mixture sum_i pi_i [C=c_i] N(mu_i, S_i) by a
/// detection sum_j v_j [C=c_j] N(z_j, R_j). Posterior components, before normalising:
///  - class in both:        pi_i v_j N(mu_i; z_j, S_i + R_j) x N(mu_ij, S_ij)  (all pairs)
///  - class only in prior:  pi_i * rho * U  x prior component unchanged
///  - class only in detect: eta * v_j * U   x detection component
/// with U the uniform pose density, rho = class_confusion_probability and eta =
/// unseen_class_prior (config.hpp). The first line is Eq. 7 exactly; the other two make the
/// update open-world so that a geometric (cross-class) association can bring in a class
/// the hypothesis never had. Their weight is tiny next to a real product (U is ~1e-2 while
/// pose densities are ~1e7), so for same-class updates they are pruned away at once.
/// With an empty prior the result is the detection itself: fusion with a uniform prior.
///
/// Beyond Eq. 7 (pose_outlier_probability eps > 0): either pose of a same-class pair may be
/// wrong (a flipped or misregistered fit), p(z|x) = (1 - eps) N + eps U and the prior
/// likewise, so each class in both also keeps
///  - pi_i (sum_j v_j) eps U x prior component unchanged    (the detection's pose was wrong)
///  - (sum_i pi_i) v_j eps U x detection component          (the hypothesis' pose was wrong)
/// (eps^2 terms dropped). Next to a consistent product they are pruned at once; when the two
/// poses contradict each other, the product's normaliser vanishes and these two remain as
/// modes for the next view to decide, where Eq. 7 alone would average them into a pose that
/// is wrong in both.
///
/// Every detection component is aligned to the prior component's working point (symmetric
/// equivalent, then dual flip) before the product; results stay in the prior's chart
/// unless |rotation| exceeds kMaxStateRotationAngle (gaussian.hpp).
///
/// Thread-safety: pure functions.

#include "common/estimation/config.hpp"
#include "common/estimation/gaussian.hpp"
#include "common/estimation/geometry.hpp"
#include "common/estimation/hypothesis.hpp"

namespace nextview::estimation {

/// N(x; a) N(x; b) = exp(log_normalizer) N(x; posterior), with b aligned to a.
struct GaussianProduct {
  Gaussian6 posterior;
  /// log N(a.mean; b.mean, a.cov + b.cov) (b aligned).
  double log_normalizer{0.0};
};
/// @throws InvalidInput (kNotPositiveDefinite) when a.cov + b.cov is not positive definite.
GaussianProduct Multiply(const Gaussian6& a, const Gaussian6& b, const Symmetry& symmetry = Symmetry::None());

/// Eq. 7 on the mixed state, unreduced, weights normalised; see the file comment.
/// `prior` may be empty (new instance). `shapes` (optional) gives class symmetries.
/// @pre prior and likelihood valid (Validate); config valid.
/// @throws InvalidInput (kIncompatible) when the posterior has no mass (no common class and
///   both open-world terms zero), (kUnknownClass) when `shapes` does not know a class.
GaussianMixture BayesUpdate(const GaussianMixture& prior, const GaussianMixture& likelihood,
                            const EstimationConfig& config, const ShapeLookup& shapes = {});

/// BayesUpdate followed by ReduceMixture; counts the observation.
/// @throws as BayesUpdate.
ObjectHypothesis UpdateHypothesis(const ObjectHypothesis& prior, const Detection& detection,
                                  const EstimationConfig& config, const ShapeLookup& shapes = {});

/// A new instance: the detection fused with a uniform prior, reduced.
ObjectHypothesis NewHypothesis(InstanceId instance_id, const Detection& detection, const EstimationConfig& config);

/// Eq. 14: p(q'|q) = sum_k w_k N(mu_k + Delta(a), S_k + Sigma(a)).
struct TransitionModel {
  /// Delta(a), added to every component mean (paper: linear); zero for a static scene.
  Vector6d mean_shift{Vector6d::Zero()};
  /// Sigma(a) as the covariance of a world-frame perturbation (dx, dy, dz, rotation about
  /// world x, y, z). The rotation block is mapped into each component's rotation-vector
  /// chart through the inverse left Jacobian, so "0.019 rad about z" means about world z
  /// for every orientation (at the identity this is the paper's e3 direction).
  Matrix6d noise_covariance{Matrix6d::Zero()};

  /// Paper V.C defaults from the config: sigma_xy in x and y, sigma_yaw about z.
  static TransitionModel FromConfig(const EstimationConfig& config);
};
/// @throws InvalidInput (kNonFinite, kNotSymmetric, kNotPositiveDefinite for a noise
///   covariance with a negative eigenvalue).
void Validate(const TransitionModel& model);
/// Applies the transition to every component; weights and classes are kept.
/// @pre model and mixture valid.
GaussianMixture TransitionUpdate(const GaussianMixture& mixture, const TransitionModel& model);

}  // namespace nextview::estimation
