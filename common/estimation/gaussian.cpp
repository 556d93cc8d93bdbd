#include "common/estimation/gaussian.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "common/estimation/check.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::estimation {
namespace {

Eigen::LLT<Matrix6d> CholeskyOrThrow(const Matrix6d& covariance) {
  Eigen::LLT<Matrix6d> llt(covariance);
  if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().minCoeff() > 0.0)) {
    throw InvalidInput(InvalidInputKind::kNotPositiveDefinite, "covariance is not positive definite");
  }
  return llt;
}

// Jacobian of a re-charting of the rotation part, lifted to 6D.
Gaussian6 Transform(const Gaussian6& g, const Eigen::Vector3d& new_rotation, const Eigen::Matrix3d& j_rotation) {
  Gaussian6 out;
  out.mean << g.mean.head<3>(), new_rotation;
  Matrix6d j = Matrix6d::Identity();
  j.bottomRightCorner<3, 3>() = j_rotation;
  out.covariance = j * g.covariance * j.transpose();
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  return out;
}

}  // namespace

void Validate(const Gaussian6& gaussian) {
  if (!gaussian.mean.allFinite() || !gaussian.covariance.allFinite()) {
    throw InvalidInput(InvalidInputKind::kNonFinite, "Gaussian has a NaN or infinite value");
  }
  const double theta = gaussian.mean.tail<3>().norm();
  if (theta > kTwoPi * (1.0 + 1e-12)) {
    throw InvalidInput(InvalidInputKind::kRotationOutOfRange,
                       "rotation vector length " + std::to_string(theta) + " is outside [0, 2*pi]");
  }
  const double scale = gaussian.covariance.cwiseAbs().maxCoeff();
  if ((gaussian.covariance - gaussian.covariance.transpose()).cwiseAbs().maxCoeff() > 1e-8 * scale) {
    throw InvalidInput(InvalidInputKind::kNotSymmetric, "covariance is not symmetric");
  }
  CholeskyOrThrow(gaussian.covariance);
}

void Validate(const GaussianMixture& mixture) {
  if (mixture.components.empty()) throw InvalidInput(InvalidInputKind::kEmptyMixture, "mixture has no component");
  double sum = 0.0;
  for (const MixtureComponent& c : mixture.components) {
    if (!std::isfinite(c.weight)) throw InvalidInput(InvalidInputKind::kNonFinite, "mixture weight is not finite");
    if (c.weight < 0.0) {
      throw InvalidInput(InvalidInputKind::kNegativeWeight, "mixture weight " + std::to_string(c.weight) + " < 0");
    }
    sum += c.weight;
    Validate(c.gaussian);
  }
  if (std::abs(sum - 1.0) > kWeightSumTolerance) {
    throw InvalidInput(InvalidInputKind::kWeightsNotNormalized,
                       "mixture weights sum to " + std::to_string(sum) + ", not 1");
  }
}

double LogDensity(const Gaussian6& gaussian, const Vector6d& x) {
  const Eigen::LLT<Matrix6d> llt = CholeskyOrThrow(gaussian.covariance);
  const Vector6d white = llt.matrixL().solve(x - gaussian.mean);
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * (white.squaredNorm() + log_det + 6.0 * kLog2Pi);
}

double LogDensity(const GaussianMixture& mixture, const Vector6d& x) {
  if (mixture.components.empty()) throw InvalidInput(InvalidInputKind::kEmptyMixture, "mixture has no component");
  double max_term = -std::numeric_limits<double>::infinity();
  std::vector<double> terms;
  terms.reserve(mixture.components.size());
  for (const MixtureComponent& c : mixture.components) {
    const double term =
        c.weight > 0.0 ? std::log(c.weight) + LogDensity(c.gaussian, x) : -std::numeric_limits<double>::infinity();
    terms.push_back(term);
    max_term = std::max(max_term, term);
  }
  if (!std::isfinite(max_term)) return max_term;
  double sum = 0.0;
  for (double term : terms) sum += std::exp(term - max_term);
  return max_term + std::log(sum);
}

double Density(const GaussianMixture& mixture, const Vector6d& x) { return std::exp(LogDensity(mixture, x)); }

Vector6d Sample(const Gaussian6& gaussian, std::mt19937_64& rng) {
  const Eigen::LLT<Matrix6d> llt = CholeskyOrThrow(gaussian.covariance);
  std::normal_distribution<double> normal(0.0, 1.0);
  Vector6d z;
  for (int i = 0; i < 6; ++i) z(i) = normal(rng);
  return gaussian.mean + llt.matrixL() * z;
}

std::size_t PickComponent(const GaussianMixture& mixture, double total_weight, std::mt19937_64& rng) {
  NEXTVIEW_EST_CHECK(!mixture.components.empty(), "sampling an empty mixture");
  std::uniform_real_distribution<double> uniform(0.0, total_weight);
  double u = uniform(rng);
  for (std::size_t k = 0; k < mixture.components.size(); ++k) {
    u -= mixture.components[k].weight;
    if (u < 0.0) return k;
  }
  return mixture.components.size() - 1;  // rounding: u ran past the last weight
}

Vector6d Sample(const GaussianMixture& mixture, std::mt19937_64& rng, ClassId* class_out) {
  NEXTVIEW_EST_CHECK(!mixture.components.empty(), "sampling an empty mixture");
  double total = 0.0;
  for (const MixtureComponent& c : mixture.components) total += c.weight;
  const std::size_t pick = PickComponent(mixture, total, rng);
  if (class_out != nullptr) *class_out = mixture.components[pick].class_id;
  return Sample(mixture.components[pick].gaussian, rng);
}

Moments ComputeMoments(const GaussianMixture& mixture) {
  NEXTVIEW_EST_CHECK(!mixture.components.empty(), "moments of an empty mixture");
  const auto heaviest = std::max_element(mixture.components.begin(), mixture.components.end(),
                                         [](const auto& a, const auto& b) { return a.weight < b.weight; });
  const Eigen::Vector3d working_point = heaviest->gaussian.mean.tail<3>();
  std::vector<Gaussian6> aligned;
  aligned.reserve(mixture.components.size());
  double total = 0.0;
  Moments m;
  for (const MixtureComponent& c : mixture.components) {
    aligned.push_back(AlignToWorkingPoint(c.gaussian, working_point));
    m.mean += c.weight * aligned.back().mean;
    total += c.weight;
  }
  NEXTVIEW_EST_CHECK(total > 0.0, "mixture has zero total weight");
  m.mean /= total;
  for (std::size_t k = 0; k < aligned.size(); ++k) {
    const Vector6d d = aligned[k].mean - m.mean;
    m.covariance += mixture.components[k].weight * (aligned[k].covariance + d * d.transpose());
  }
  m.covariance /= total;
  return m;
}

std::vector<ClassProbability> ClassHistogram(const GaussianMixture& mixture) {
  std::map<ClassId, double> mass;
  double total = 0.0;
  for (const MixtureComponent& c : mixture.components) {
    mass[c.class_id] += c.weight;
    total += c.weight;
  }
  std::vector<ClassProbability> histogram;
  histogram.reserve(mass.size());
  for (const auto& [id, m] : mass) histogram.push_back({id, total > 0.0 ? m / total : 0.0});
  return histogram;
}

GaussianMixture ConditionOnClass(const GaussianMixture& mixture, ClassId class_id) {
  GaussianMixture out;
  double mass = 0.0;
  for (const MixtureComponent& c : mixture.components) {
    if (c.class_id == class_id) {
      out.components.push_back(c);
      mass += c.weight;
    }
  }
  if (!(mass > 0.0)) {
    throw InvalidInput(InvalidInputKind::kUnknownClass,
                       "class " + std::to_string(class_id) + " has no probability mass in the mixture");
  }
  for (MixtureComponent& c : out.components) c.weight /= mass;
  return out;
}

Gaussian6 DualGaussian(const Gaussian6& gaussian) {
  const Eigen::Vector3d r = gaussian.mean.tail<3>();
  return Transform(gaussian, DualRotationVector(r), DualRotationVectorJacobian(r));
}

Gaussian6 Canonicalize(const Gaussian6& gaussian) {
  return gaussian.mean.tail<3>().norm() > kPi ? DualGaussian(gaussian) : gaussian;
}

Gaussian6 KeepNearWorkingPoint(const Gaussian6& gaussian) {
  return gaussian.mean.tail<3>().norm() > kMaxStateRotationAngle ? DualGaussian(gaussian) : gaussian;
}

Gaussian6 AlignToWorkingPoint(const Gaussian6& gaussian, const Eigen::Vector3d& r_working_point,
                              const Symmetry& symmetry) {
  Gaussian6 g = gaussian;
  if (symmetry.kind != Symmetry::Kind::kNone) {
    // R -> R * S for S in the symmetry group: exp(r + dr) S = exp(r') exp(S^T Jr(r) dr), so
    // dr' = Jr(r')^-1 S^T Jr(r) dr.
    const Eigen::Vector3d r = g.mean.tail<3>();
    const Eigen::Matrix3d R = RotationMatrixFromRotationVector(r);
    const Eigen::Matrix3d R_sym =
        NearestSymmetricEquivalent(RotationMatrixFromRotationVector(r_working_point), R, symmetry);
    const Eigen::Matrix3d S = R.transpose() * R_sym;
    if ((S - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-12) {
      const Eigen::Vector3d r_sym = RotationVectorFromRotationMatrix(R_sym);
      g = Transform(g, r_sym, RightJacobianInverse(r_sym) * S.transpose() * RightJacobian(r));
    }
  }
  const Eigen::Vector3d r = g.mean.tail<3>();
  if (r.norm() > 1e-9) {
    const Eigen::Vector3d dual = DualRotationVector(r);
    if ((dual - r_working_point).squaredNorm() < (r - r_working_point).squaredNorm()) return DualGaussian(g);
  }
  return g;
}

}  // namespace nextview::estimation
