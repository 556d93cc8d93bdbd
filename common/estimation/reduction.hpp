#pragma once
/// @file
/// Mixture reduction after a Bayes update: prune tiny weights, then merge pairs by
/// Runnalls' criterion (upper bound on the KL divergence the merge causes, A. R. Runnalls,
/// "Kullback-Leibler approach to Gaussian mixture reduction", IEEE TAES 2007). Merges are
/// moment-preserving and only between components of the same class, so the class
/// histogram is unchanged by merging.

#include "common/estimation/config.hpp"
#include "common/estimation/gaussian.hpp"

namespace nextview::estimation {

/// Runnalls' cost B(a, b) = 1/2 [(wa + wb) log|S_ab| - wa log|S_a| - wb log|S_b|], S_ab the
/// moment-matched covariance. @pre same class, positive-definite covariances.
double RunnallsCost(const MixtureComponent& a, const MixtureComponent& b);

/// Moment-preserving merge of a and b (b written in a's chart when a is heavier, and vice
/// versa); weight wa + wb. @pre same class.
MixtureComponent MergeComponents(const MixtureComponent& a, const MixtureComponent& b);

/// 1. Drops components with weight < prune_weight (the heaviest always stays), renormalises.
/// 2. Merges the cheapest same-class pair while more than max_components remain, or while
///    the cheapest cost is below merge_cost_threshold.
/// 3. If more classes than max_components remain, drops the lightest component (and
///    renormalises) until the limit holds.
/// Output weights sum to one; |rotation| <= kMaxStateRotationAngle.
/// @pre mixture valid, config valid.
GaussianMixture ReduceMixture(const GaussianMixture& mixture, const EstimationConfig& config);

}  // namespace nextview::estimation
