#include "common/estimation/reduction.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/estimation/check.hpp"

namespace nextview::estimation {
namespace {

double LogDet(const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance);
  NEXTVIEW_EST_CHECK(llt.info() == Eigen::Success, "covariance in reduction is not positive definite");
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

double Cost(const MixtureComponent& a, double log_det_a, const MixtureComponent& b, double log_det_b) {
  const MixtureComponent merged = MergeComponents(a, b);
  return 0.5 * (merged.weight * LogDet(merged.gaussian.covariance) - a.weight * log_det_a - b.weight * log_det_b);
}

}  // namespace

MixtureComponent MergeComponents(const MixtureComponent& a, const MixtureComponent& b) {
  NEXTVIEW_EST_CHECK(a.class_id == b.class_id, "merging components of different classes");
  const double w = a.weight + b.weight;
  NEXTVIEW_EST_CHECK(w > 0.0, "merging two zero-weight components");
  // Write the lighter component in the heavier one's chart (working point).
  const bool a_heavier = a.weight >= b.weight;
  const MixtureComponent& heavy = a_heavier ? a : b;
  const MixtureComponent& light = a_heavier ? b : a;
  const Gaussian6 light_aligned = AlignToWorkingPoint(light.gaussian, heavy.gaussian.mean.tail<3>());
  const double wh = heavy.weight / w;
  const double wl = light.weight / w;
  MixtureComponent merged;
  merged.weight = w;
  merged.class_id = a.class_id;
  merged.gaussian.mean = wh * heavy.gaussian.mean + wl * light_aligned.mean;
  const Vector6d dh = heavy.gaussian.mean - merged.gaussian.mean;
  const Vector6d dl = light_aligned.mean - merged.gaussian.mean;
  merged.gaussian.covariance =
      wh * (heavy.gaussian.covariance + dh * dh.transpose()) + wl * (light_aligned.covariance + dl * dl.transpose());
  merged.gaussian.covariance = 0.5 * (merged.gaussian.covariance + merged.gaussian.covariance.transpose());
  merged.gaussian = KeepNearWorkingPoint(merged.gaussian);
  return merged;
}

double RunnallsCost(const MixtureComponent& a, const MixtureComponent& b) {
  return Cost(a, LogDet(a.gaussian.covariance), b, LogDet(b.gaussian.covariance));
}

GaussianMixture ReduceMixture(const GaussianMixture& mixture, const EstimationConfig& config) {
  NEXTVIEW_EST_CHECK(!mixture.components.empty(), "reducing an empty mixture");
  double total = 0.0;
  double heaviest = 0.0;
  for (const MixtureComponent& c : mixture.components) {
    total += c.weight;
    heaviest = std::max(heaviest, c.weight);
  }
  NEXTVIEW_EST_CHECK(total > 0.0, "reducing a mixture without mass");

  // 1. Prune (relative weights), keeping at least the heaviest component.
  std::vector<MixtureComponent> comps;
  comps.reserve(mixture.components.size());
  bool kept_heaviest = false;
  for (const MixtureComponent& c : mixture.components) {
    const bool is_heaviest = !kept_heaviest && c.weight == heaviest;
    if (c.weight > 0.0 && (c.weight >= config.prune_weight * total || is_heaviest)) {
      comps.push_back({c.weight, KeepNearWorkingPoint(c.gaussian), c.class_id});
      kept_heaviest = kept_heaviest || is_heaviest;
    }
  }

  // 2./3. Greedy Runnalls merging over same-class pairs; a symmetric cost table, updated
  // only in the merged component's row after each merge.
  const std::size_t n0 = comps.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> log_det(n0);
  for (std::size_t i = 0; i < n0; ++i) log_det[i] = LogDet(comps[i].gaussian.covariance);
  std::vector<double> cost(n0 * n0, inf);
  auto pair_cost = [&](std::size_t i, std::size_t j) {
    return comps[i].class_id == comps[j].class_id ? Cost(comps[i], log_det[i], comps[j], log_det[j]) : inf;
  };
  for (std::size_t i = 0; i < n0; ++i) {
    for (std::size_t j = i + 1; j < n0; ++j) cost[i * n0 + j] = cost[j * n0 + i] = pair_cost(i, j);
  }
  std::vector<bool> alive(n0, true);
  std::size_t n_alive = n0;
  const auto max_components = static_cast<std::size_t>(config.max_components);
  while (n_alive > 1) {
    double best = inf;
    std::size_t bi = 0;
    std::size_t bj = 0;
    for (std::size_t i = 0; i < n0; ++i) {
      if (!alive[i]) continue;
      for (std::size_t j = i + 1; j < n0; ++j) {
        if (alive[j] && cost[i * n0 + j] < best) {
          best = cost[i * n0 + j];
          bi = i;
          bj = j;
        }
      }
    }
    const bool over = n_alive > max_components;
    if ((over && best < inf) || best < config.merge_cost_threshold) {
      comps[bi] = MergeComponents(comps[bi], comps[bj]);
      log_det[bi] = LogDet(comps[bi].gaussian.covariance);
      alive[bj] = false;
      --n_alive;
      for (std::size_t k = 0; k < n0; ++k) {
        if (alive[k] && k != bi) cost[bi * n0 + k] = cost[k * n0 + bi] = pair_cost(bi, k);
      }
    } else if (over) {
      // More classes than slots: drop the lightest component.
      std::size_t lightest = n0;
      for (std::size_t k = 0; k < n0; ++k) {
        if (alive[k] && (lightest == n0 || comps[k].weight < comps[lightest].weight)) lightest = k;
      }
      alive[lightest] = false;
      --n_alive;
    } else {
      break;
    }
  }

  GaussianMixture out;
  out.components.reserve(n_alive);
  double kept = 0.0;
  for (std::size_t i = 0; i < n0; ++i) {
    if (alive[i]) {
      out.components.push_back(comps[i]);
      kept += comps[i].weight;
    }
  }
  for (MixtureComponent& c : out.components) c.weight /= kept;
  return out;
}

}  // namespace nextview::estimation
