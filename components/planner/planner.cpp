#include "components/planner/planner.hpp"

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

#include "components/planner/belief.hpp"
#include "components/planner/evaluation.hpp"
#include "components/planner/policies.hpp"
#include "components/planner/prediction.hpp"
#include "components/planner/unknown_space.hpp"
#include "components/planner/worker_pool.hpp"

namespace nextview::planner {

/// What a planner keeps from plan to plan: its settings, worker threads, and the models
/// predictions are made with (with their per-class tables).
struct Planner::Impl {
  /// @pre the three are valid (Planner's constructor checked them).
  Impl(PlannerConfig planner_config, const estimation::EstimationConfig& estimation_config,
       perception::MeasurementModel model, const sim::ObjectDatabase& database, Strategy planner_strategy)
      : config(std::move(planner_config)),
        estimation(estimation_config),
        strategy(planner_strategy),
        pool(config.workers),
        intrinsics(config.camera.Intrinsics()),
        beliefs(config, estimation, database),
        predictor(config, estimation, std::move(model), database, beliefs, intrinsics),
        sight{config, intrinsics},
        unreachable_ids(config.UnreachableIds()) {}

  /// The plan's fixed inputs, for the steps that evaluate candidates.
  [[nodiscard]] PlanContext Context(const UnknownSpace& unknown, const PlanInput& input) const {
    return {config, beliefs, predictor, sight, unknown, input, unreachable_ids};
  }

  const PlannerConfig config;
  const estimation::EstimationConfig estimation;
  const Strategy strategy;
  WorkerPool pool;
  const sim::CameraIntrinsics intrinsics;
  const BeliefModel beliefs;
  ObservationPredictor predictor;
  const SightModel sight;
  const std::vector<std::uint32_t> unreachable_ids;
};

namespace {

/// Per candidate, why it cannot be evaluated from `from` (empty: it can).
std::vector<std::string> UnavailableReasons(const PlanContext& context, const CameraPlace& from) {
  std::vector<std::string> unavailable;
  for (const Candidate& candidate : context.input.candidates)
    unavailable.push_back(UnavailableReason(context, candidate, from));
  return unavailable;
}

/// Plan::unknown_workspace_m3 and revealable_m3 (-1 both when the plan does not explore).
struct ExplorationProgress {
  bool exploring{false};
  double unknown_workspace_m3{-1.0};
  double revealable_m3{-1.0};
};

ExplorationProgress MeasureExploration(const PlannerConfig& config, const PlanInput& input, const UnknownSpace& unknown,
                                       const std::vector<CandidateEvaluation>& rows) {
  ExplorationProgress progress;
  progress.exploring = ExplorationOn(config, input.occupancy);
  progress.unknown_workspace_m3 = progress.exploring ? unknown.UnknownWorkspaceVolume() : -1.0;
  progress.revealable_m3 = progress.exploring ? 0.0 : -1.0;
  for (const auto& c : rows)
    if (progress.exploring && c.status == CandidateStatus::kOk)
      progress.revealable_m3 = std::max(progress.revealable_m3, c.unknown_volume_m3);
  return progress;
}

/// Termination (paper V.D): every object satisfied, or the step limit. Beyond the paper
/// (explore_until_m3 > 0): not while some candidate would still reveal more unknown
/// workspace than that, where undiscovered objects may hide. Decided on what is left to
/// see, not on what the last move saw, so a wasted move (back to a view already taken) does
/// not end the search. Without a map nothing is known about unknown space: exploration
/// cannot be finished. Returns why it terminates, or nullopt.
std::optional<std::string> TerminationReason(const PlannerConfig& config, const Belief& belief, bool nothing_skipped,
                                             const ExplorationProgress& progress, int step) {
  const bool explored =
      config.explore_until_m3 <= 0.0 || (progress.exploring && progress.revealable_m3 < config.explore_until_m3);
  if (belief.all_satisfied && nothing_skipped && explored)
    return config.explore_until_m3 > 0.0 ? "every object is satisfied and the workspace explored"
                                         : "every object is satisfied";
  if (step >= config.max_steps) return "step limit reached (" + std::to_string(config.max_steps) + " moves)";
  return std::nullopt;
}

/// Indices of the rows with status kOk, ascending.
std::vector<std::size_t> EvaluatedRows(const std::vector<CandidateEvaluation>& rows) {
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].status == CandidateStatus::kOk) ok.push_back(i);
  return ok;
}

}  // namespace

Planner::Planner(PlannerConfig config, estimation::EstimationConfig estimation, perception::MeasurementModel model,
                 const sim::ObjectDatabase& database) {
  const Strategy strategy = ParseStrategy(config.strategy);
  config.Validate();
  estimation.Validate();
  model.Validate();
  impl_ = std::make_unique<Impl>(std::move(config), estimation, std::move(model), database, strategy);
}

Planner::~Planner() = default;

const PlannerConfig& Planner::config() const { return impl_->config; }

const estimation::EstimationConfig& Planner::estimation_config() const { return impl_->estimation; }

Plan Planner::MakePlan(const PlanInput& input) {
  const auto started = std::chrono::steady_clock::now();
  const auto n = static_cast<Eigen::Index>(input.candidates.size());
  if (input.travel_cost && (input.travel_cost->rows() != n || input.travel_cost->cols() != n))
    throw std::invalid_argument("PlanInput::travel_cost is " + std::to_string(input.travel_cost->rows()) + " x " +
                                std::to_string(input.travel_cost->cols()) + " for " + std::to_string(n) +
                                " candidates");
  Impl& impl = *impl_;
  Plan plan;
  plan.strategy = impl.config.strategy;

  const Belief belief = impl.beliefs.MakeBelief(*input.belief, &plan.skipped_objects);
  plan.current_entropy = belief.entropy_now;
  impl.predictor.EnsureDiscrimination(belief);
  const UnknownSpace unknown = PrepareUnknownSpace(impl.sight, belief, input);
  plan.views_taken = unknown.taken_views;
  plan.unexplained_cells = unknown.unexplained_cells;

  const PlanContext context = impl.Context(unknown, input);
  const CameraPlace from = WhereTheCameraStands(input);
  const std::vector<std::string> unavailable = UnavailableReasons(context, from);
  CandidateEvaluations evaluated = impl.strategy == Strategy::kLookahead
                                       ? EvaluateByLookahead(context, impl.pool, belief, from, unavailable)
                                       : EvaluateOneStep(context, impl.pool, belief, from, unavailable);
  plan.candidates = std::move(evaluated.rows);

  const ExplorationProgress progress = MeasureExploration(impl.config, input, unknown, plan.candidates);
  plan.unknown_workspace_m3 = progress.unknown_workspace_m3;
  plan.revealable_m3 = progress.revealable_m3;
  const bool nothing_skipped = plan.skipped_objects.empty();
  if (auto reason = TerminationReason(impl.config, belief, nothing_skipped, progress, input.step)) {
    plan.terminate = true;
    plan.reason = std::move(*reason);
  } else if (const std::vector<std::size_t> ok = EvaluatedRows(plan.candidates); ok.empty()) {
    plan.reason = "no candidate could be evaluated";
  } else {
    const PolicyInput policy_input{
        .config = impl.config,
        .candidates = input.candidates,
        .rows = plan.candidates,
        .ok = ok,
        .X_world_from = from.X_world_camera,
        .from_candidate = from.candidate_index,
        .travel_cost = input.travel_cost,
        .step = input.step,
        .only_unknown_space_left =
            progress.exploring && belief.all_satisfied && nothing_skipped && impl.config.explore_until_m3 > 0.0,
        .unknown = unknown,
        .unknown_m3 = evaluated.unknown_m3,
        .in_sight = evaluated.in_sight,
    };
    const PolicyChoice choice = PolicyFor(impl.strategy)(policy_input);
    for (std::size_t i : choice.tour) plan.tour.push_back(plan.candidates[i].viewpoint_id);
    if (choice.chosen) plan.chosen_viewpoint_id = plan.candidates[*choice.chosen].viewpoint_id;
  }
  plan.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace nextview::planner
