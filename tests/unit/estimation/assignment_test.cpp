#include "common/estimation/assignment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "common/estimation/errors.hpp"

namespace nextview::estimation {
namespace {

// Minimum total cost over all injective row -> column maps (infinity when none is feasible).
double BruteForce(const Eigen::MatrixXd& cost) {
  std::vector<int> columns(static_cast<std::size_t>(cost.cols()));
  std::iota(columns.begin(), columns.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double total = 0.0;
    for (int i = 0; i < cost.rows(); ++i) total += cost(i, columns[static_cast<std::size_t>(i)]);
    best = std::min(best, total);
  } while (std::next_permutation(columns.begin(), columns.end()));
  return best;
}

TEST(AssignmentTest, FindsTheOptimumOfRandomRectangularTablesWithForbiddenPairs) {
  std::mt19937_64 rng(71);
  std::uniform_real_distribution<double> value(0.0, 10.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> size(1, 5);
  std::uniform_int_distribution<int> extra(0, 2);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = size(rng);
    const int cols = rows + extra(rng);  // at most 7 columns: 5040 permutations
    Eigen::MatrixXd cost(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j)
        cost(i, j) = unit(rng) < 0.3 ? std::numeric_limits<double>::infinity() : value(rng);
    }
    const double best = BruteForce(cost);
    const auto result = SolveAssignment(cost);
    if (!std::isfinite(best)) {
      EXPECT_FALSE(result.has_value()) << trial;
      continue;
    }
    ASSERT_TRUE(result.has_value()) << trial;
    std::vector<int> used = *result;
    std::sort(used.begin(), used.end());
    EXPECT_TRUE(std::adjacent_find(used.begin(), used.end()) == used.end());
    double total = 0.0;
    for (int i = 0; i < rows; ++i) total += cost(i, (*result)[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(total, best, 1e-9) << trial;
  }
}

TEST(AssignmentTest, BeatsGreedyOnTheClassicCounterexample) {
  Eigen::MatrixXd cost(2, 2);
  cost << 1.0, 2.0, 1.5, 10.0;  // greedy row by row: 1 + 10; optimum 2 + 1.5
  const auto result = SolveAssignment(cost);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ((*result)[0], 1);
  EXPECT_EQ((*result)[1], 0);
}

TEST(AssignmentTest, RejectsBadTables) {
  EXPECT_THROW(SolveAssignment(Eigen::MatrixXd::Zero(3, 2)), InvalidInput);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 2);
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SolveAssignment(nan), InvalidInput);
  EXPECT_TRUE(SolveAssignment(Eigen::MatrixXd(0, 3)).has_value());
}

}  // namespace
}  // namespace nextview::estimation
