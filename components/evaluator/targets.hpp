#pragma once
/// @file
/// The evaluation's targets, judged on its runs: so that the report says which hold, by how
/// much each is met or missed, and whether the difference is more than chance.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace nextview::evaluator {

/// One strategy's runs, in scene order (every strategy over the same scenes).
struct StrategyRuns {
  std::vector<double> steps;
  std::vector<double> movement_cost;
  /// Ended by its termination rule (not by the step limit, nor by a failure).
  std::vector<bool> terminated;
  /// Each run's recognition rate at steps 1 to 4 (a run that ended keeps its last).
  std::array<std::vector<double>, 4> recognition;
};

struct TargetCheck {
  std::string target;
  /// The figures it is judged on, e.g. "5.64 against 6.05: -0.41 (95% interval -0.58 to -0.24), p = 2.62e-05"
  /// (means, their paired difference, the Wilcoxon signed-rank test's two-sided p).
  std::string measured;
  bool met{false};
};

/// The targets that the strategies present allow: greedy fewer steps than
/// incremental and incremental fewer than random, each with p < 0.05 (Wilcoxon signed-rank,
/// two-sided); greedy's mean movement cost below each baseline's; greedy's mean recognition
/// rate at least each baseline's at steps 2, 3 and 4; greedy terminating in at least 95% of its
/// runs; and, given `evaluation_s` (the whole evaluation's wall time), at most 60 minutes.
/// Differences are paired (same scenes), with a Student-t 95% interval of their mean; means
/// within 1e-9 of each other are equal.
/// @throws std::invalid_argument when two strategies' runs differ in number.
std::vector<TargetCheck> JudgeTargets(const std::map<std::string, StrategyRuns>& runs,
                                      std::optional<double> evaluation_s);

}  // namespace nextview::evaluator
