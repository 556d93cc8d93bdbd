#pragma once
// The outputs of `nextview eval` beyond the run tables: summary.csv, the paper's Figs. 6 and
// 7, the paired tests, the targets judged, and report.md.

#include <cstddef>
#include <filesystem>
#include <string>

#include "components/nextview/eval.hpp"
#include "components/nextview/eval_records.hpp"

namespace nextview::app {

/// How this invocation went.
struct EvalTally {
  std::size_t runs_done_now{0};  ///< runs made in this invocation (the others were kept)
  std::size_t failed{0};         ///< of those, the failed ones
  double wall_s{0.0};            ///< this invocation's time for them
};

/// "1h02m" or "3m05s" (whole seconds).
std::string DurationText(double s);

/// Writes summary.csv, fig6a_steps.png, fig6b_cost.png, fig7a_termination.png,
/// fig7b_rates.png and report.md into `out`, and prints the summary, tests and targets.
void ReportEval(const EvalOptions& options, const std::filesystem::path& out, const EvalRuns& runs,
                const EvalTally& tally);

}  // namespace nextview::app
