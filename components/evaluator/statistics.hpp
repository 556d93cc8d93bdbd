#pragma once
/// @file
/// The statistics the evaluation reports: means with 95% confidence intervals and
/// the Wilcoxon signed-rank test for paired samples (same scenes, two strategies).

#include <span>

namespace nextview::evaluator {

struct MeanInterval {
  double mean{0.0};
  /// Half-width of the 95% interval (Student t); 0 with fewer than two samples.
  double half_width_95{0.0};
  int n{0};
};
MeanInterval Mean95(std::span<const double> values);

struct WilcoxonResult {
  /// Pairs with a non-zero difference (zeros are dropped, Wilcoxon's convention).
  int n{0};
  /// Sum of the ranks of the positive differences a - b.
  double w_plus{0.0};
  /// Two-sided p-value: exact (all 2^n sign patterns, mid-ranks for ties) for n <= 30,
  /// normal approximation with tie and continuity correction above.
  double p_two_sided{1.0};
  bool exact{false};
};
/// Paired test of a against b (same length). @throws std::invalid_argument on unequal lengths.
WilcoxonResult WilcoxonSignedRank(std::span<const double> a, std::span<const double> b);

/// Two-sided 97.5% quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double StudentT975(int dof);

}  // namespace nextview::evaluator
