#include "components/evaluator/targets.hpp"

#include "components/evaluator/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nextview::evaluator {
namespace {

// Means that differ by less are equal: sums of the same numbers in another order differ in the
// last bits, which must not decide a target (the Wilcoxon test rounds its differences alike).
constexpr double kSame = 1e-9;
// Fewer steps must be more than chance: the two-sided p of the signed-rank test under this.
constexpr double kSignificance = 0.05;
// Greedy must end by its termination rule in at least this share of its runs.
constexpr double kTerminationShare = 0.95;
// The whole evaluation's wall time.
constexpr double kEvaluationLimitS = 3600.0;

struct Paired {
  double mean_a{0.0}, mean_b{0.0};
  MeanInterval difference;  ///< of a - b
  WilcoxonResult test;
};

Paired Compare(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return {Mean95(a).mean, Mean95(b).mean, Mean95(d), WilcoxonSignedRank(a, b)};
}

/// "5.64 against 6.05: -0.41 (95% interval -0.58 to -0.24), p = 2.62e-05", with `digits` decimals.
std::string Measured(const Paired& p, int digits) {
  const auto& d = p.difference;
  const std::string interval = d.n < 2 ? fmt::format("no interval ({} scene{})", d.n, d.n == 1 ? "" : "s")
                                       : fmt::format("95% interval {:+.{}f} to {:+.{}f}", d.mean - d.half_width_95,
                                                     digits, d.mean + d.half_width_95, digits);
  return fmt::format("{:.{}f} against {:.{}f}: {:+.{}f} ({}), p = {:.3g}", p.mean_a, digits, p.mean_b, digits, d.mean,
                     digits, interval, p.test.p_two_sided);
}

}  // namespace

std::vector<TargetCheck> JudgeTargets(const std::map<std::string, StrategyRuns>& runs,
                                      std::optional<double> evaluation_s) {
  // One run per scene in every list, or the pairs would not be the same scenes.
  const std::size_t scenes = runs.empty() ? 0 : runs.begin()->second.steps.size();
  for (const auto& [strategy, r] : runs) {
    bool same = r.steps.size() == scenes && r.movement_cost.size() == scenes && r.terminated.size() == scenes;
    for (const auto& at_step : r.recognition) same = same && at_step.size() == scenes;
    if (!same)
      throw std::invalid_argument(
          fmt::format("JudgeTargets: {}'s runs are not one per scene of the {} scenes", strategy, scenes));
  }
  std::vector<TargetCheck> checks;
  const auto has = [&](const char* s) { return runs.count(s) > 0; };
  for (const auto& [fewer, more] : {std::pair{"greedy", "incremental"}, std::pair{"incremental", "random"}}) {
    if (!has(fewer) || !has(more)) continue;
    const Paired p = Compare(runs.at(fewer).steps, runs.at(more).steps);
    checks.push_back({fmt::format("{} takes fewer steps than {}, p < {}", fewer, more, kSignificance), Measured(p, 2),
                      p.mean_a < p.mean_b - kSame && p.test.p_two_sided < kSignificance});
  }
  if (has("greedy")) {
    const StrategyRuns& greedy = runs.at("greedy");
    for (const auto& [baseline, other] : runs) {
      if (baseline == "greedy") continue;
      const Paired p = Compare(greedy.movement_cost, other.movement_cost);
      checks.push_back(
          {fmt::format("greedy's movement cost is below {}'s", baseline), Measured(p, 2), p.mean_a < p.mean_b - kSame});
    }
    for (const auto& [baseline, other] : runs) {
      if (baseline == "greedy") continue;
      std::string measured;
      bool met = true;
      for (int step = 2; step <= 4; ++step) {
        const Paired p = Compare(greedy.recognition[step - 1], other.recognition[step - 1]);
        measured += fmt::format("{}step {}: {}", step > 2 ? "; " : "", step, Measured(p, 3));
        met = met && p.mean_a >= p.mean_b - kSame;
      }
      checks.push_back(
          {fmt::format("greedy's recognition rate is at least {}'s at steps 2, 3 and 4", baseline), measured, met});
    }
    const auto n = static_cast<double>(std::max<std::size_t>(1, greedy.terminated.size()));
    const double rate = static_cast<double>(std::count(greedy.terminated.begin(), greedy.terminated.end(), true)) / n;
    checks.push_back({fmt::format("greedy terminates in at least {:.0f}% of its runs", 100.0 * kTerminationShare),
                      fmt::format("{:.1f}%", 100.0 * rate), rate >= kTerminationShare});
  }
  if (evaluation_s) {
    const long tenths = std::lround(*evaluation_s * 10.0);  // tenths: 3600.2 s must not read as 60 min 00 s
    checks.push_back({fmt::format("the whole evaluation takes at most {:.0f} minutes", kEvaluationLimitS / 60.0),
                      fmt::format("{} min {:04.1f} s", tenths / 600, static_cast<double>(tenths % 600) / 10.0),
                      *evaluation_s <= kEvaluationLimitS});
  }
  return checks;
}

}  // namespace nextview::evaluator
