#include "common/estimation/entropy.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_util.hpp"

namespace nextview::estimation {
namespace {

TEST(EntropyTest, BoundOfASingleGaussianIsItsExactEntropy) {
  std::mt19937_64 rng(51);
  for (int i = 0; i < 5; ++i) {
    const Gaussian6 g = testing::RandomGaussian(rng, 0.01, 0.05);
    const double exact = 0.5 * std::log(std::pow(2 * kPi * std::exp(1.0), 6) * g.covariance.determinant());
    const GaussianMixture m = testing::SingleComponent(g);
    EXPECT_NEAR(EntropyUpperBound(m), exact, 1e-10);
    EXPECT_NEAR(GaussianEntropy(g), exact, 1e-10);
    const EntropyEstimate mc = MonteCarloEntropy(m, 20000, rng);
    EXPECT_NEAR(mc.value, exact, 4 * mc.standard_error);
  }
}

TEST(EntropyTest, BoundIsNeverBelowTheMonteCarloEntropy) {
  std::mt19937_64 rng(52);
  std::uniform_int_distribution<int> count(2, 6);
  std::uniform_real_distribution<double> weight(0.05, 1.0);
  std::uniform_real_distribution<double> spread(0.0, 0.05);
  for (int trial = 0; trial < 30; ++trial) {
    GaussianMixture m;
    const Gaussian6 centre = testing::RandomGaussian(rng, 0.01, 0.05);
    const double s = spread(rng);  // from heavily overlapping to well separated
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      Gaussian6 g = centre;
      g.mean += s * Vector6d::Random();
      g.covariance = testing::RandomCovariance(rng, 0.01, 0.05);
      m.components.push_back({weight(rng), g, 0});
    }
    testing::Normalize(m);
    const EntropyEstimate mc = MonteCarloEntropy(m, 4000, rng);
    EXPECT_GE(EntropyUpperBound(m), mc.value - 4 * mc.standard_error) << "trial " << trial;
  }
}

TEST(EntropyTest, TotalIsTheSumOverObjectsAndSatisfactionUsesTheThreshold) {
  Gaussian6 sharp;
  sharp.covariance = testing::DiagonalCovariance(0.002, 0.02);
  Gaussian6 broad;
  broad.covariance = testing::DiagonalCovariance(0.05, 0.5);
  std::vector<ObjectHypothesis> objects(2);
  objects[0].belief = testing::SingleComponent(sharp);
  objects[1].belief = testing::SingleComponent(broad);
  EXPECT_NEAR(TotalEntropyUpperBound(objects), GaussianEntropy(sharp) + GaussianEntropy(broad), 1e-12);
  const EstimationConfig config;
  EXPECT_TRUE(IsSatisfied(objects[0], config));
  EXPECT_FALSE(IsSatisfied(objects[1], config));
}

}  // namespace
}  // namespace nextview::estimation
