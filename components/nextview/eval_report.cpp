#include "components/nextview/eval_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "components/evaluator/plots.hpp"
#include "components/evaluator/statistics.hpp"
#include "components/evaluator/targets.hpp"
#include "components/nextview/episode.hpp"
#include "components/nextview/eval_settings.hpp"
#include "components/nextview/profiles.hpp"

namespace nextview::app {
namespace {

// Recognition is reported at steps 1 to 4 (the paper's Fig. 7b; the targets judge 2 to 4).
constexpr int kRecognitionSteps = static_cast<int>(std::tuple_size_v<decltype(evaluator::StrategyRuns::recognition)>);
// The targets' figures are set for an evaluation of this many scenes (the paper's 80 runs).
constexpr int kScenesOfTheTargets = 80;

using RunList = std::vector<const RunRecord*>;

/// What the summary of every strategy makes: summary.csv, the report's table, the figures and
/// each strategy's runs for the paired tests and the targets.
struct Figures {
  std::string summary_csv;
  std::string table =
      "| strategy | runs | mean steps (95% interval) | mean movement cost | termination rate |"
      " recognition rate at steps 1 / 2 / 3 / 4 |\n|---|---|---|---|---|---|\n";
  evaluator::BarChart steps_chart{"Fig. 6a: steps to termination (mean, 95% interval)", "steps", {}, {}, {}};
  evaluator::BarChart cost_chart{"Fig. 6b: movement cost (mean, 95% interval)", "cost", {}, {}, {}};
  evaluator::LineChart termination{"Fig. 7a: runs terminated by iteration", "iteration", "fraction", {}, 0.0, 1.0};
  evaluator::LineChart rates{
      "Fig. 7b: recognition rate; 'class': class detection rate", "iteration", "rate", {}, 0.0, 1.0};
  std::map<std::string, evaluator::StrategyRuns> runs_of;
};

/// Value of a per-step series at iteration k; runs that stopped earlier keep their last value.
double AtStep(const RunRecord& r, int k, double StepRow::*field) {
  if (r.rows.empty()) return 0.0;
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(k - 1), r.rows.size() - 1);
  return r.rows[i].*field;
}

std::string SummaryHeader() {
  std::string header = "strategy,runs,failed_runs,mean_steps,steps_ci95,mean_cost,cost_ci95,termination_rate";
  for (int k = 1; k <= kRecognitionSteps; ++k)
    header += fmt::format(",class_detection_rate_step{},recognition_rate_step{}", k, k);
  return header + "\n";
}

/// Appends the strategy's runs (in scene order) to `of`; returns (terminated, failed) runs.
std::pair<int, int> CollectRuns(const RunList& list, evaluator::StrategyRuns& of) {
  int terminated = 0, failed_runs = 0;
  for (const auto* r : list) {
    if (!r->failure.empty()) ++failed_runs;
    of.steps.push_back(r->steps);
    of.movement_cost.push_back(r->movement_cost);
    of.terminated.push_back(r->terminated && r->satisfied);
    terminated += of.terminated.back();
  }
  return {terminated, failed_runs};
}

/// The mean class detection and recognition rates at steps 1 to 4 onto the summary line, each
/// run's recognition into `of`; returns the recognition rates as the table shows them.
std::string RatesAtSteps(const RunList& list, evaluator::StrategyRuns& of, std::string& summary_line) {
  std::string recognition_at;
  for (int k = 1; k <= kRecognitionSteps; ++k) {
    double cdr = 0.0, rr = 0.0;
    for (const auto* r : list) {
      cdr += AtStep(*r, k, &StepRow::class_detection_rate);
      of.recognition[k - 1].push_back(AtStep(*r, k, &StepRow::recognition_rate));
      rr += of.recognition[k - 1].back();
    }
    const double n = std::max<double>(1.0, static_cast<double>(list.size()));
    summary_line += fmt::format(",{:.4f},{:.4f}", cdr / n, rr / n);
    recognition_at += fmt::format("{}{:.3f}", k > 1 ? " / " : "", rr / n);
  }
  return recognition_at;
}

/// The strategy's lines of Figs. 7a and 7b: by each iteration, the share of runs terminated
/// and the mean rates.
void AddSeries(const std::string& strategy, const RunList& list, int max_iterations, Figures& figures) {
  evaluator::LineChart::Series term{strategy, {}, {}}, det{strategy + " class", {}, {}}, rec{strategy, {}, {}};
  for (int k = 1; k <= max_iterations; ++k) {
    int by_k = 0;
    double cdr = 0.0, rr = 0.0;
    for (const auto* r : list) {
      by_k += r->terminated && r->satisfied && r->steps <= k;
      cdr += AtStep(*r, k, &StepRow::class_detection_rate);
      rr += AtStep(*r, k, &StepRow::recognition_rate);
    }
    const double n = std::max<double>(1.0, static_cast<double>(list.size()));
    term.x.push_back(k);
    term.y.push_back(by_k / n);
    det.x.push_back(k);
    det.y.push_back(cdr / n);
    rec.x.push_back(k);
    rec.y.push_back(rr / n);
  }
  figures.termination.series.push_back(term);
  figures.rates.series.push_back(rec);
  figures.rates.series.push_back(det);
}

void AddStrategy(const std::string& strategy, const RunList& list, int max_iterations, Figures& figures) {
  auto& of = figures.runs_of[strategy];
  const auto [terminated, failed_runs] = CollectRuns(list, of);
  const auto s = evaluator::Mean95(of.steps), c = evaluator::Mean95(of.movement_cost);
  const double termination_rate = list.empty() ? 0.0 : double(terminated) / static_cast<double>(list.size());
  std::string line = fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}", strategy, list.size(), failed_runs,
                                 s.mean, s.half_width_95, c.mean, c.half_width_95, termination_rate);
  const std::string recognition_at = RatesAtSteps(list, of, line);
  figures.summary_csv += line + "\n";
  figures.table +=
      fmt::format("| {} | {} | {:.2f} ± {:.2f} | {:.2f} ± {:.2f} | {:.1f}% | {} |\n", strategy, list.size(), s.mean,
                  s.half_width_95, c.mean, c.half_width_95, 100.0 * termination_rate, recognition_at);
  figures.steps_chart.labels.push_back(strategy);
  figures.steps_chart.values.push_back(s.mean);
  figures.steps_chart.half_widths.push_back(s.half_width_95);
  figures.cost_chart.labels.push_back(strategy);
  figures.cost_chart.values.push_back(c.mean);
  figures.cost_chart.half_widths.push_back(c.half_width_95);
  AddSeries(strategy, list, max_iterations, figures);
}

/// Per strategy, in the order given and each in scene order: the summary and the figures.
Figures Summarize(const EvalOptions& options, const EvalRuns& runs) {
  std::map<std::string, RunList> by_strategy;
  for (const auto& [key, r] : runs) by_strategy[r.strategy].push_back(&r);
  int max_iterations = 1;
  for (const auto& [key, r] : runs) max_iterations = std::max(max_iterations, static_cast<int>(r.rows.size()));
  Figures figures;
  figures.summary_csv = SummaryHeader();
  for (const auto& strategy : options.strategies) AddStrategy(strategy, by_strategy[strategy], max_iterations, figures);
  return figures;
}

void WriteFigures(const std::filesystem::path& out, const Figures& figures) {
  std::ofstream(out / "summary.csv", std::ios::trunc) << figures.summary_csv;
  evaluator::WriteBarChart(out / "fig6a_steps.png", figures.steps_chart);
  evaluator::WriteBarChart(out / "fig6b_cost.png", figures.cost_chart);
  evaluator::WriteLineChart(out / "fig7a_termination.png", figures.termination);
  evaluator::WriteLineChart(out / "fig7b_rates.png", figures.rates);
}

/// Greedy against each baseline, and the baselines against each other (the paper's ordering:
/// greedy, incremental, random). W+ sums the ranks where the first has more.
std::string PairedTests(const EvalOptions& options, const std::map<std::string, evaluator::StrategyRuns>& runs_of) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& strategy : options.strategies)
    if (strategy != "greedy") pairs.emplace_back("greedy", strategy);
  pairs.emplace_back("incremental", "random");
  std::string tests;
  for (const auto& [a, b] : pairs) {
    if (!runs_of.count(a) || !runs_of.count(b) || runs_of.at(a).steps.size() != runs_of.at(b).steps.size()) continue;
    if (tests.empty()) tests = "| pair | steps: W+, n, p (two-sided) | movement cost: W+, n, p |\n|---|---|---|\n";
    const auto ws = evaluator::WilcoxonSignedRank(runs_of.at(a).steps, runs_of.at(b).steps);
    const auto wc = evaluator::WilcoxonSignedRank(runs_of.at(a).movement_cost, runs_of.at(b).movement_cost);
    tests += fmt::format("| {} vs {} | {:.1f}, {}, {:.3g}{} | {:.1f}, {}, {:.3g}{} |\n", a, b, ws.w_plus, ws.n,
                         ws.p_two_sided, ws.exact ? " (exact)" : "", wc.w_plus, wc.n, wc.p_two_sided,
                         wc.exact ? " (exact)" : "");
  }
  return tests;
}

struct JudgedTargets {
  std::string text;
  int missed{0};
};

/// The targets judged on the runs; the time only when this invocation made them all.
JudgedTargets JudgeTargetsOfRuns(const EvalOptions& options,
                                 const std::map<std::string, evaluator::StrategyRuns>& runs_of, const EvalRuns& runs,
                                 const EvalTally& tally) {
  JudgedTargets judged;
  if (tally.failed > 0) {
    // A failed run's partial steps and cost would pair as if it were a run.
    judged.text = fmt::format("Targets not judged: {} run{} failed (rerun to resume them).\n", tally.failed,
                              tally.failed == 1 ? "" : "s");
    return judged;
  }
  const bool all_now = tally.runs_done_now == runs.size();
  const auto checks = evaluator::JudgeTargets(runs_of, all_now ? std::optional(tally.wall_s) : std::nullopt);
  judged.text = fmt::format(
      "Targets judged on these runs{}{}. Differences are paired (the first named minus the other, same scenes) with "
      "a 95% interval of their mean; p is the two-sided Wilcoxon signed-rank test's.\n\n",
      options.scenes == kScenesOfTheTargets
          ? ""
          : fmt::format(" ({} scenes; the targets are set for the default {})", options.scenes, kScenesOfTheTargets),
      all_now
          ? ""
          : fmt::format(" (the time is not judged: {} runs were kept from before)", runs.size() - tally.runs_done_now));
  judged.text +=
      checks.empty() ? "No target applies to these strategies.\n" : "| target | measured | |\n|---|---|---|\n";
  for (const auto& check : checks) {
    judged.text += fmt::format("| {} | {} | {} |\n", check.target, check.measured, check.met ? "met" : "**missed**");
    judged.missed += !check.met;
  }
  return judged;
}

std::string IntroText(const EvalOptions& options, const EvalRuns& runs, const EvalTally& tally) {
  // Runs kept from an earlier invocation are not timed again: their episodes' own times say
  // what the whole evaluation cost.
  double episodes_s = 0.0;
  for (const auto& [key, r] : runs) episodes_s += r.wall_s;
  return fmt::format(
      "{} random scenes (seed {}, 1 to {} objects from the 100-class database), strategies {}, start viewpoint {}, "
      "step limit {}, profile {} ({}); {} episodes at once; this invocation took {} ({} runs done in it); the {} "
      "episodes took {} together. Build {} (every setting in settings.txt).\n\n",
      options.scenes, options.seed, options.max_objects, fmt::join(options.strategies, ", "),
      StartViewpoint(options.config_root), options.max_steps, options.profile, FindProfile(options.profile).source,
      options.jobs, DurationText(tally.wall_s), tally.runs_done_now, runs.size(), DurationText(episodes_s),
      ExecutableFingerprint());
}

std::string TerminationText(bool explores) {
  return explores ? "\nTermination: every object's Eq. 13 bound under the threshold and no viewpoint left that would "
                    "reveal more than planner.explore_until_m3 of unknown workspace (beyond the paper: exploration; "
                    "unknown space a view taken saw through and left unknown counts nothing for that view again "
                    "and half for another, space it had behind occupied cells nothing for it again), within the step "
                    "limit."
                  : "\nTermination: every object's Eq. 13 bound under the threshold within the step limit (the paper's "
                    "planner, no exploration).";
}

std::string BesideThePaperText(bool explores) {
  return std::string(
             "\n## Beside the paper\n\nThe paper (Eidenberger & Scharinger 2010, Fig. 6) reports 1.68 average steps "
             "for its planner over 80 runs, fewer steps and lower movement cost than the random and incremental "
             "strategies.") +
         (explores ? " Its runs end when the objects found are known well enough; these also explore the occluded "
                     "space (the paper's future work), which takes more views: the step counts compare strategies "
                     "here, not this system with the paper's. Without exploration (`--profile paper`) every "
                     "strategy stops after the first view, whose detections (millimetres, a degree) already meet the "
                     "entropy threshold.\n\n"
                   : "\n\n");
}

void WriteReport(const std::filesystem::path& path, const EvalOptions& options, const EvalRuns& runs,
                 const EvalTally& tally, const std::string& table, const std::string& tests,
                 const std::string& targets) {
  const bool explores = PlannerExplores(options.config_root);
  std::ofstream report(path, std::ios::trunc);
  report << "# nextview evaluation: strategies compared (paper VI.B, Figs. 6 and 7)\n\n"
         << IntroText(options, runs, tally) << "## Summary\n\n"
         << table << TerminationText(explores)
         << " Recognition: class right and ADD-S under 10% of the object's diameter.\n\n"
         << "## Targets\n\n"
         << targets << "\n"
         << "## Paired tests (Wilcoxon signed-rank, same scenes)\n\n"
         << tests << BesideThePaperText(explores)
         << "![steps](fig6a_steps.png) ![cost](fig6b_cost.png)\n\n![termination](fig7a_termination.png) "
            "![rates](fig7b_rates.png)\n";
}

}  // namespace

std::string DurationText(double s) {
  const int total = static_cast<int>(std::lround(std::max(s, 0.0)));
  return total >= 3600 ? fmt::format("{}h{:02d}m", total / 3600, total / 60 % 60)
                       : fmt::format("{}m{:02d}s", total / 60, total % 60);
}

void ReportEval(const EvalOptions& options, const std::filesystem::path& out, const EvalRuns& runs,
                const EvalTally& tally) {
  const Figures figures = Summarize(options, runs);
  WriteFigures(out, figures);
  const std::string tests = PairedTests(options, figures.runs_of);
  const JudgedTargets targets = JudgeTargetsOfRuns(options, figures.runs_of, runs, tally);
  WriteReport(out / "report.md", options, runs, tally, figures.table, tests, targets.text);
  std::cerr << fmt::format("nextview eval: {} runs ({} failed) in {}; report {}\n", runs.size(), tally.failed,
                           DurationText(tally.wall_s), (out / "report.md").string());
  std::cout << figures.table << "\n" << tests << "\n" << targets.text;
  if (targets.missed)
    std::cerr << fmt::format("nextview eval: {} target(s) missed (report.md, Targets)\n", targets.missed);
}

}  // namespace nextview::app
