#pragma once
/// @file
/// Entropy of pose mixtures (paper Eq. 13, D = 6, natural log).

#include <random>
#include <span>

#include "common/estimation/config.hpp"
#include "common/estimation/gaussian.hpp"
#include "common/estimation/hypothesis.hpp"

namespace nextview::estimation {

/// Differential entropy of one Gaussian: 1/2 log((2 pi e)^6 |S|).
double GaussianEntropy(const Gaussian6& gaussian);

/// Eq. 13 for one object: sum_k w_k [-log w_k + 1/2 log((2 pi e)^6 |S_k|)]. With the joint
/// class/pose weights it bounds both the pose entropy h(phi) and the mixed-state entropy
/// H(C) + h(phi | C). Zero-weight components add nothing.
/// @pre valid mixture (positive-definite covariances).
double EntropyUpperBound(const GaussianMixture& mixture);
/// Eq. 13 summed over objects.
double TotalEntropyUpperBound(std::span<const ObjectHypothesis> objects);
/// Object satisfied: its bound is below config.entropy_threshold.
bool IsSatisfied(const ObjectHypothesis& object, const EstimationConfig& config);

struct EntropyEstimate {
  double value{0.0};
  double standard_error{0.0};
};
/// Monte Carlo estimate of the differential entropy -E[log p(phi)] of the pose mixture
/// (for checking the bound). @pre valid mixture, samples >= 2.
EntropyEstimate MonteCarloEntropy(const GaussianMixture& mixture, int samples, std::mt19937_64& rng);

}  // namespace nextview::estimation
