#include "components/evaluator/targets.hpp"

#include "components/evaluator/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace nextview::evaluator {
namespace {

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

std::string Difference(const MeanInterval& d, const char* number = "{:+.2f}") {
  const auto f = [number](double v) { return fmt::format(fmt::runtime(number), v); };
  return fmt::format("{} (95% interval {} to {})", f(d.mean), f(d.mean - d.half_width_95), f(d.mean + d.half_width_95));
}

}  // namespace

std::vector<TargetCheck> CheckIssueTargets(const std::map<std::string, StrategyRuns>& runs,
                                           std::optional<double> evaluation_s) {
  // One run per scene in every list, or the pairs would not be the same scenes.
  const std::size_t scenes = runs.empty() ? 0 : runs.begin()->second.steps.size();
  for (const auto& [strategy, r] : runs) {
    bool same = r.steps.size() == scenes && r.movement_cost.size() == scenes && r.terminated.size() == scenes;
    for (const auto& at_step : r.recognition) same = same && at_step.size() == scenes;
    if (!same)
      throw std::invalid_argument(
          fmt::format("CheckIssueTargets: {}'s runs are not one per scene of the {} scenes", strategy, scenes));
  }
  std::vector<TargetCheck> checks;
  const auto has = [&](const char* s) { return runs.count(s) > 0; };
  for (const auto& [fewer, more] : {std::pair{"greedy", "incremental"}, std::pair{"incremental", "random"}}) {
    if (!has(fewer) || !has(more)) continue;
    const Paired p = Compare(runs.at(fewer).steps, runs.at(more).steps);
    checks.push_back({fmt::format("{} takes fewer steps than {}, p < 0.05", fewer, more),
                      fmt::format("{:.2f} against {:.2f}: {}, p = {:.2g}", p.mean_a, p.mean_b, Difference(p.difference),
                                  p.test.p_two_sided),
                      p.difference.mean < 0.0 && p.test.p_two_sided < 0.05});
  }
  if (!has("greedy")) return checks;
  const StrategyRuns& greedy = runs.at("greedy");
  for (const auto& [baseline, other] : runs) {
    if (baseline == "greedy") continue;
    const Paired p = Compare(greedy.movement_cost, other.movement_cost);
    checks.push_back({fmt::format("greedy's movement cost is below {}'s", baseline),
                      fmt::format("{:.2f} against {:.2f}: {}, p = {:.2g}", p.mean_a, p.mean_b, Difference(p.difference),
                                  p.test.p_two_sided),
                      p.difference.mean < 0.0});
  }
  for (const auto& [baseline, other] : runs) {
    if (baseline == "greedy") continue;
    std::string measured;
    bool met = true;
    for (int k = 2; k <= 4; ++k) {
      const Paired p = Compare(greedy.recognition[k - 1], other.recognition[k - 1]);
      measured += fmt::format("{}step {}: {:.3f} against {:.3f}, {}, p = {:.2g}", k > 2 ? "; " : "", k, p.mean_a,
                              p.mean_b, Difference(p.difference, "{:+.3f}"), p.test.p_two_sided);
      // Means compared, not their difference (the same up to rounding, which must not decide).
      met = met && p.mean_a >= p.mean_b;
    }
    checks.push_back(
        {fmt::format("greedy's recognition rate is at least {}'s at steps 2, 3 and 4", baseline), measured, met});
  }
  const auto n = static_cast<double>(std::max<std::size_t>(1, greedy.terminated.size()));
  const double rate = static_cast<double>(std::count(greedy.terminated.begin(), greedy.terminated.end(), true)) / n;
  checks.push_back(
      {"greedy terminates in at least 95% of its runs", fmt::format("{:.1f}%", 100.0 * rate), rate >= 0.95});
  if (evaluation_s)
    checks.push_back({"the whole evaluation takes at most 60 minutes", fmt::format("{:.1f} min", *evaluation_s / 60.0),
                      *evaluation_s <= 3600.0});
  return checks;
}

}  // namespace nextview::evaluator
