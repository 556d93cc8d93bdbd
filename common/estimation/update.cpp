#include "common/estimation/update.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/estimation/errors.hpp"
#include "common/estimation/reduction.hpp"

namespace nextview::estimation {
namespace {

bool HasClass(const GaussianMixture& mixture, ClassId class_id) {
  return std::any_of(mixture.components.begin(), mixture.components.end(),
                     [class_id](const MixtureComponent& c) { return c.class_id == class_id && c.weight > 0.0; });
}

}  // namespace

GaussianProduct Multiply(const Gaussian6& a, const Gaussian6& b, const Symmetry& symmetry) {
  const Gaussian6 b_aligned = AlignToWorkingPoint(b, a.mean.tail<3>(), symmetry);
  const Matrix6d s = a.covariance + b_aligned.covariance;
  const Eigen::LLT<Matrix6d> llt(s);
  if (llt.info() != Eigen::Success || !(llt.matrixLLT().diagonal().minCoeff() > 0.0)) {
    throw InvalidInput(InvalidInputKind::kNotPositiveDefinite, "sum of covariances is not positive definite");
  }
  const Vector6d innovation = b_aligned.mean - a.mean;
  const Vector6d white = llt.matrixL().solve(innovation);
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  // Gain K = Sa S^-1 (S symmetric), posterior Sa S^-1 Sb: the symmetric form of Sa - K Sa.
  const Matrix6d gain = llt.solve(a.covariance).transpose();
  GaussianProduct product;
  product.log_normalizer = -0.5 * (white.squaredNorm() + log_det + 6.0 * kLog2Pi);
  product.posterior.mean = a.mean + gain * innovation;
  const Matrix6d covariance = gain * b_aligned.covariance;
  product.posterior.covariance = 0.5 * (covariance + covariance.transpose());
  product.posterior = KeepNearWorkingPoint(product.posterior);
  return product;
}

GaussianMixture BayesUpdate(const GaussianMixture& prior, const GaussianMixture& likelihood,
                            const EstimationConfig& config, const ShapeLookup& shapes) {
  GaussianMixture posterior;
  if (prior.components.empty()) {
    // Uniform prior: the posterior is the likelihood itself (the constant cancels).
    for (const MixtureComponent& c : likelihood.components) {
      if (c.weight > 0.0) posterior.components.push_back({c.weight, KeepNearWorkingPoint(c.gaussian), c.class_id});
    }
    if (posterior.components.empty()) throw InvalidInput(InvalidInputKind::kEmptyMixture, "detection has no mass");
    double total = 0.0;
    for (const MixtureComponent& c : posterior.components) total += c.weight;
    for (MixtureComponent& c : posterior.components) c.weight /= total;
    return posterior;
  }

  const double log_uniform = std::log(config.UniformPoseDensity());
  std::vector<double> log_weights;
  posterior.components.reserve(prior.components.size() * likelihood.components.size() + likelihood.components.size());
  const bool robust = config.pose_outlier_probability > 0.0;
  const double log_outlier = robust ? std::log(config.pose_outlier_probability) + log_uniform : 0.0;
  for (const MixtureComponent& p : prior.components) {
    if (!(p.weight > 0.0)) continue;
    if (HasClass(likelihood, p.class_id)) {
      const Symmetry symmetry = SymmetryOf(shapes, p.class_id);
      double same_class_weight = 0.0;
      for (const MixtureComponent& m : likelihood.components) {
        if (m.class_id != p.class_id || !(m.weight > 0.0)) continue;
        const GaussianProduct product = Multiply(p.gaussian, m.gaussian, symmetry);
        log_weights.push_back(std::log(p.weight) + std::log(m.weight) + product.log_normalizer);
        posterior.components.push_back({0.0, product.posterior, p.class_id});
        same_class_weight += m.weight;
      }
      if (robust) {  // the detection's pose was wrong: the prior component unchanged
        log_weights.push_back(std::log(p.weight) + std::log(same_class_weight) + log_outlier);
        posterior.components.push_back({0.0, KeepNearWorkingPoint(p.gaussian), p.class_id});
      }
    } else if (config.class_confusion_probability > 0.0) {
      log_weights.push_back(std::log(p.weight) + std::log(config.class_confusion_probability) + log_uniform);
      posterior.components.push_back({0.0, KeepNearWorkingPoint(p.gaussian), p.class_id});
    }
  }
  if (robust) {  // the hypothesis' pose was wrong: the detection component alone
    for (const MixtureComponent& m : likelihood.components) {
      if (!(m.weight > 0.0)) continue;
      double same_class_weight = 0.0;
      for (const MixtureComponent& p : prior.components)
        if (p.class_id == m.class_id && p.weight > 0.0) same_class_weight += p.weight;
      if (!(same_class_weight > 0.0)) continue;
      log_weights.push_back(std::log(same_class_weight) + std::log(m.weight) + log_outlier);
      posterior.components.push_back({0.0, KeepNearWorkingPoint(m.gaussian), m.class_id});
    }
  }
  if (config.unseen_class_prior > 0.0) {
    for (const MixtureComponent& m : likelihood.components) {
      if (!(m.weight > 0.0) || HasClass(prior, m.class_id)) continue;
      log_weights.push_back(std::log(config.unseen_class_prior) + std::log(m.weight) + log_uniform);
      posterior.components.push_back({0.0, KeepNearWorkingPoint(m.gaussian), m.class_id});
    }
  }

  const double max_log_weight = log_weights.empty() ? -std::numeric_limits<double>::infinity()
                                                    : *std::max_element(log_weights.begin(), log_weights.end());
  if (!std::isfinite(max_log_weight)) {
    throw InvalidInput(InvalidInputKind::kIncompatible,
                       "prior and detection share no class and open-world terms are off");
  }
  double total = 0.0;
  for (std::size_t k = 0; k < log_weights.size(); ++k) {
    posterior.components[k].weight = std::exp(log_weights[k] - max_log_weight);
    total += posterior.components[k].weight;
  }
  // Components that underflowed to exactly zero carry nothing; drop them here.
  std::erase_if(posterior.components, [](const MixtureComponent& c) { return !(c.weight > 0.0); });
  for (MixtureComponent& c : posterior.components) c.weight /= total;
  return posterior;
}

ObjectHypothesis UpdateHypothesis(const ObjectHypothesis& prior, const Detection& detection,
                                  const EstimationConfig& config, const ShapeLookup& shapes) {
  ObjectHypothesis posterior;
  posterior.instance_id = prior.instance_id;
  posterior.belief = ReduceMixture(BayesUpdate(prior.belief, detection.likelihood, config, shapes), config);
  posterior.observations = prior.observations + 1;
  return posterior;
}

ObjectHypothesis NewHypothesis(InstanceId instance_id, const Detection& detection, const EstimationConfig& config) {
  ObjectHypothesis hypothesis;
  hypothesis.instance_id = instance_id;
  hypothesis.belief = ReduceMixture(BayesUpdate(GaussianMixture{}, detection.likelihood, config), config);
  hypothesis.observations = 1;
  return hypothesis;
}

TransitionModel TransitionModel::FromConfig(const EstimationConfig& config) {
  TransitionModel model;
  const double var_xy = config.motion_sigma_xy_m * config.motion_sigma_xy_m;
  model.noise_covariance.diagonal() << var_xy, var_xy, 0.0, 0.0, 0.0,
      config.motion_sigma_yaw_rad * config.motion_sigma_yaw_rad;
  return model;
}

void Validate(const TransitionModel& model) {
  if (!model.mean_shift.allFinite() || !model.noise_covariance.allFinite()) {
    throw InvalidInput(InvalidInputKind::kNonFinite, "transition model has a NaN or infinite value");
  }
  if (model.mean_shift.tail<3>().norm() > kPi) {
    throw InvalidInput(InvalidInputKind::kRotationOutOfRange, "transition rotation shift is longer than pi");
  }
  const Matrix6d& q = model.noise_covariance;
  const double scale = q.cwiseAbs().maxCoeff();
  if ((q - q.transpose()).cwiseAbs().maxCoeff() > 1e-8 * scale) {
    throw InvalidInput(InvalidInputKind::kNotSymmetric, "transition noise covariance is not symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(q, Eigen::EigenvaluesOnly);
  if (eigen.eigenvalues().minCoeff() < -1e-12 * scale) {
    throw InvalidInput(InvalidInputKind::kNotPositiveDefinite, "transition noise covariance has a negative eigenvalue");
  }
}

GaussianMixture TransitionUpdate(const GaussianMixture& mixture, const TransitionModel& model) {
  GaussianMixture out = mixture;
  for (MixtureComponent& c : out.components) {
    Gaussian6 g = KeepNearWorkingPoint(c.gaussian);
    Matrix6d map = Matrix6d::Identity();
    map.bottomRightCorner<3, 3>() = LeftJacobianInverse(g.mean.tail<3>());
    g.covariance += map * model.noise_covariance * map.transpose();
    g.covariance = 0.5 * (g.covariance + g.covariance.transpose());
    g.mean += model.mean_shift;
    c.gaussian = KeepNearWorkingPoint(g);
  }
  return out;
}

}  // namespace nextview::estimation
