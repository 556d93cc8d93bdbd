#include "common/estimation/reduction.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_util.hpp"

namespace nextview::estimation {
namespace {

using testing::Normalize;
using testing::RandomCovariance;

GaussianMixture ClusteredMixture(std::mt19937_64& rng, int n, ClassId class_id, const Vector6d& centre) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> weight(0.2, 1.0);
  GaussianMixture m;
  for (int k = 0; k < n; ++k) {
    Gaussian6 g;
    for (int i = 0; i < 6; ++i) g.mean(i) = centre(i) + (i < 3 ? 0.01 : 0.05) * normal(rng);
    g.covariance = RandomCovariance(rng, 0.01, 0.05);
    m.components.push_back({weight(rng), g, class_id});
  }
  Normalize(m);
  return m;
}

Vector6d Centre(double x, double angle) {
  Vector6d c;
  c << x, 0.1, 0.2, angle * Eigen::Vector3d(0.6, 0.0, 0.8);
  return c;
}

TEST(ReductionTest, MergeIsMomentPreserving) {
  std::mt19937_64 rng(41);
  const GaussianMixture pair = ClusteredMixture(rng, 2, 3, Centre(0.0, 1.0));
  const MixtureComponent merged = MergeComponents(pair.components[0], pair.components[1]);
  const Moments moments = ComputeMoments(pair);
  EXPECT_NEAR(merged.weight, 1.0, 1e-15);
  EXPECT_LT((merged.gaussian.mean - moments.mean).norm(), 1e-14);
  EXPECT_LT((merged.gaussian.covariance - moments.covariance).norm(), 1e-14);
  EXPECT_EQ(merged.class_id, 3);
}

TEST(ReductionTest, ReductionPreservesTotalWeightMeanAndCovariance) {
  std::mt19937_64 rng(42);
  EstimationConfig config;
  config.prune_weight = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    for (int k : {1, 2, 3}) {
      config.max_components = k;
      const GaussianMixture m = ClusteredMixture(rng, 12, 1, Centre(0.05 * trial, 0.3 + 0.1 * trial));
      const GaussianMixture reduced = ReduceMixture(m, config);
      ASSERT_LE(reduced.components.size(), static_cast<std::size_t>(k));
      double total = 0.0;
      for (const auto& c : reduced.components) total += c.weight;
      EXPECT_NEAR(total, 1.0, 1e-12);
      const Moments before = ComputeMoments(m);
      const Moments after = ComputeMoments(reduced);
      EXPECT_LT((after.mean - before.mean).norm(), 1e-12);
      EXPECT_LT((after.covariance - before.covariance).norm(), 1e-12 * before.covariance.norm() + 1e-15);
    }
  }
}

TEST(ReductionTest, MergesOnlyWithinAClassSoTheHistogramIsUnchanged) {
  std::mt19937_64 rng(43);
  GaussianMixture m;
  for (ClassId c : {ClassId{2}, ClassId{5}, ClassId{9}}) {
    const GaussianMixture part = ClusteredMixture(rng, 4, c, Centre(0.0, 0.5));
    for (auto component : part.components) {
      component.weight *= c / 16.0;
      m.components.push_back(component);
    }
  }
  EstimationConfig config;
  config.max_components = 5;
  config.merge_cost_threshold = 0.0;
  const GaussianMixture reduced = ReduceMixture(m, config);
  EXPECT_EQ(reduced.components.size(), 5u);
  const auto before = ClassHistogram(m);
  const auto after = ClassHistogram(reduced);
  ASSERT_EQ(before.size(), after.size());
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(before[i].probability, after[i].probability, 1e-12);
}

TEST(ReductionTest, MoreClassesThanSlotsKeepsTheHeaviest) {
  std::mt19937_64 rng(44);
  GaussianMixture m;
  const double weights[] = {0.1, 0.4, 0.2, 0.3};
  for (int c = 0; c < 4; ++c)
    m.components.push_back({weights[c], testing::RandomGaussian(rng, 0.01, 0.05), ClassId(c)});
  EstimationConfig config;
  config.max_components = 2;
  const GaussianMixture reduced = ReduceMixture(m, config);
  ASSERT_EQ(reduced.components.size(), 2u);
  EXPECT_EQ(reduced.components[0].class_id, 1);
  EXPECT_EQ(reduced.components[1].class_id, 3);
  EXPECT_NEAR(reduced.components[0].weight, 4.0 / 7.0, 1e-12);
}

TEST(ReductionTest, PrunesTinyWeightsAndRenormalises) {
  std::mt19937_64 rng(45);
  GaussianMixture m;
  m.components = {{0.6, testing::RandomGaussian(rng, 0.01, 0.05), 0},
                  {0.4 - 1e-7, testing::RandomGaussian(rng, 0.01, 0.05), 1},
                  {1e-7, testing::RandomGaussian(rng, 0.01, 0.05), 0}};
  const GaussianMixture reduced = ReduceMixture(m, EstimationConfig{});
  ASSERT_EQ(reduced.components.size(), 2u);
  EXPECT_NEAR(reduced.components[0].weight + reduced.components[1].weight, 1.0, 1e-15);
}

TEST(ReductionTest, RunnallsCostIsNonNegativeAndZeroForIdenticalComponents) {
  std::mt19937_64 rng(46);
  for (int i = 0; i < 200; ++i) {
    const GaussianMixture pair = ClusteredMixture(rng, 2, 0, Centre(0.0, 1.5));
    EXPECT_GE(RunnallsCost(pair.components[0], pair.components[1]), -1e-12);
    MixtureComponent twin = pair.components[0];
    EXPECT_NEAR(RunnallsCost(pair.components[0], twin), 0.0, 1e-12);
  }
}

TEST(ReductionTest, MergesTheCheapestPairFirst) {
  std::mt19937_64 rng(47);
  const Gaussian6 a = testing::RandomGaussian(rng, 0.01, 0.05);
  Gaussian6 near = a;
  near.mean(0) += 0.001;
  Gaussian6 far = a;
  far.mean(0) += 0.2;
  GaussianMixture m;
  m.components = {{0.3, a, 0}, {0.4, far, 0}, {0.3, near, 0}};
  EstimationConfig config;
  config.max_components = 2;
  const GaussianMixture reduced = ReduceMixture(m, config);
  ASSERT_EQ(reduced.components.size(), 2u);
  EXPECT_NEAR(reduced.components[0].weight, 0.6, 1e-12);
  EXPECT_NEAR(reduced.components[0].gaussian.mean(0), a.mean(0) + 0.0005, 1e-12);
  EXPECT_EQ(reduced.components[1].gaussian.mean, far.mean);
}

}  // namespace
}  // namespace nextview::estimation
