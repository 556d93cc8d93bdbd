#pragma once
// Shared helpers for the estimation unit tests: seeded random poses, covariances, mixtures.

#include <cmath>
#include <random>

#include "common/estimation/gaussian.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::estimation::testing {

inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

/// Rotation vector with angle uniform in [min_angle, max_angle].
inline Eigen::Vector3d RandomRotationVector(std::mt19937_64& rng, double min_angle, double max_angle) {
  std::uniform_real_distribution<double> angle(min_angle, max_angle);
  return angle(rng) * RandomUnitVector(rng);
}

/// Random SPD covariance with standard deviations about sigma_t (m) and sigma_r (rad) and
/// random correlations.
inline Matrix6d RandomCovariance(std::mt19937_64& rng, double sigma_t, double sigma_r) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix6d a;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) a(i, j) = normal(rng);
  }
  const Matrix6d correlation = a * a.transpose() / 12.0 + 0.5 * Matrix6d::Identity();
  Vector6d scale;
  scale << sigma_t, sigma_t, sigma_t, sigma_r, sigma_r, sigma_r;
  Matrix6d covariance = scale.asDiagonal() * correlation * scale.asDiagonal();
  return 0.5 * (covariance + covariance.transpose());
}

inline Gaussian6 RandomGaussian(std::mt19937_64& rng, double sigma_t, double sigma_r, double max_angle = 1.0) {
  std::uniform_real_distribution<double> position(-0.3, 0.3);
  Gaussian6 g;
  g.mean << position(rng), position(rng), position(rng), RandomRotationVector(rng, 0.1, max_angle);
  g.covariance = RandomCovariance(rng, sigma_t, sigma_r);
  return g;
}

inline Matrix6d DiagonalCovariance(double sigma_t, double sigma_r) {
  Vector6d d;
  d << sigma_t * sigma_t, sigma_t * sigma_t, sigma_t * sigma_t, sigma_r * sigma_r, sigma_r * sigma_r, sigma_r * sigma_r;
  return d.asDiagonal();
}

inline GaussianMixture SingleComponent(const Gaussian6& g, ClassId class_id = 0) {
  GaussianMixture m;
  m.components.push_back({1.0, g, class_id});
  return m;
}

inline void Normalize(GaussianMixture& m) {
  double total = 0.0;
  for (const auto& c : m.components) total += c.weight;
  for (auto& c : m.components) c.weight /= total;
}

}  // namespace nextview::estimation::testing
