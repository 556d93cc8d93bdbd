#include "common/estimation/entropy.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/estimation/check.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::estimation {
namespace {

constexpr double kLog2PiE = 2.8378770664093454836;  // log(2 pi e) = kLog2Pi + 1

double LogDetOrThrow(const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance);
  if (llt.info() != Eigen::Success) {
    throw InvalidInput(InvalidInputKind::kNotPositiveDefinite, "covariance is not positive definite");
  }
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

}  // namespace

double GaussianEntropy(const Gaussian6& gaussian) {
  return 0.5 * (6.0 * kLog2PiE + LogDetOrThrow(gaussian.covariance));
}

double EntropyUpperBound(const GaussianMixture& mixture) {
  double bound = 0.0;
  for (const MixtureComponent& c : mixture.components) {
    if (c.weight > 0.0) bound += c.weight * (-std::log(c.weight) + GaussianEntropy(c.gaussian));
  }
  return bound;
}

double TotalEntropyUpperBound(std::span<const ObjectHypothesis> objects) {
  double total = 0.0;
  for (const ObjectHypothesis& o : objects) total += EntropyUpperBound(o.belief);
  return total;
}

bool IsSatisfied(const ObjectHypothesis& object, const EstimationConfig& config) {
  return EntropyUpperBound(object.belief) < config.entropy_threshold;
}

EntropyEstimate MonteCarloEntropy(const GaussianMixture& mixture, int samples, std::mt19937_64& rng) {
  NEXTVIEW_EST_CHECK(samples >= 2, "Monte Carlo entropy needs at least two samples");
  // Factorise once; each sample then costs one triangular solve per component.
  struct Prepared {
    Eigen::LLT<Matrix6d> llt;
    double log_constant;
  };
  std::vector<Prepared> prepared;
  for (const MixtureComponent& c : mixture.components) {
    Eigen::LLT<Matrix6d> llt(c.gaussian.covariance);
    NEXTVIEW_EST_CHECK(llt.info() == Eigen::Success, "covariance is not positive definite");
    const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    const double log_w = c.weight > 0.0 ? std::log(c.weight) : -std::numeric_limits<double>::infinity();
    prepared.push_back({llt, log_w - 0.5 * (log_det + 6.0 * kLog2Pi)});
  }
  std::vector<double> terms(mixture.components.size());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int s = 0; s < samples; ++s) {
    const Vector6d x = Sample(mixture, rng);
    double max_term = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < prepared.size(); ++k) {
      const Vector6d white = prepared[k].llt.matrixL().solve(x - mixture.components[k].gaussian.mean);
      terms[k] = prepared[k].log_constant - 0.5 * white.squaredNorm();
      max_term = std::max(max_term, terms[k]);
    }
    double acc = 0.0;
    for (double t : terms) acc += std::exp(t - max_term);
    const double neg_log_p = -(max_term + std::log(acc));
    sum += neg_log_p;
    sum_sq += neg_log_p * neg_log_p;
  }
  const double n = samples;
  const double mean = sum / n;
  const double variance = std::max(0.0, (sum_sq - n * mean * mean) / (n - 1.0));
  return {mean, std::sqrt(variance / n)};
}

}  // namespace nextview::estimation
