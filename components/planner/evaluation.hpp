#pragma once
/// @file
/// Evaluating a plan's candidates: which can be evaluated at all, the one-step rows of Table
/// II (work shared out per candidate and object), and the look-ahead's rows (per candidate).
/// Each step reads the plan's fixed inputs (PlanContext) const& from the worker threads.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "components/planner/belief.hpp"
#include "components/planner/exploration_tour.hpp"
#include "components/planner/plan.hpp"
#include "components/planner/planner_config.hpp"
#include "components/planner/prediction.hpp"
#include "components/planner/unknown_space.hpp"
#include "components/planner/worker_pool.hpp"

namespace nextview::planner {

/// What every evaluation of one plan reads; fixed while the workers run.
struct PlanContext {
  const PlannerConfig& config;
  const BeliefModel& beliefs;
  const ObservationPredictor& predictor;
  const SightModel& sight;
  const UnknownSpace& unknown;
  const PlanInput& input;
  /// PlannerConfig::UnreachableIds().
  std::span<const std::uint32_t> unreachable_ids;
};

/// Where the camera stands: the given viewpoint id, else (0) the candidate at the camera's
/// pose (SamePose; 0 when none is); the pose, identity when not finite; the index of the
/// candidate with that id (nullopt when none has it).
struct CameraPlace {
  std::uint32_t viewpoint_id{0};
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  std::optional<std::size_t> candidate_index;
};
[[nodiscard]] CameraPlace WhereTheCameraStands(const PlanInput& input);

/// The movement cost from `from` to input.candidates[to] (TravelCost: PlanInput::travel_cost
/// when the camera stands at a candidate, else MovementCost).
[[nodiscard]] double MoveCost(const PlanContext& context, const CameraPlace& from, std::size_t to);

/// Why a candidate cannot be evaluated from `from`, or empty: a pose not finite, listed in
/// unreachable_viewpoints, not reachable (Candidate::reachable, PlanInput::reachable), or
/// where the camera stands (unless allow_stay).
[[nodiscard]] std::string UnavailableReason(const PlanContext& context, const Candidate& candidate,
                                            const CameraPlace& from);

/// The rows of a plan's candidates (in PlanInput::candidates order) and what the exploration
/// tour needs of them.
struct CandidateEvaluations {
  std::vector<CandidateEvaluation> rows;
  /// Per candidate, the unknown volume in view (one-step evaluation; empty for lookahead).
  std::vector<double> unknown_m3;
  /// Per candidate, its revealable samples in sight (one-step evaluation with
  /// exploration_tour; empty otherwise).
  std::vector<TourSight> in_sight;
};

/// Greedy, random, incremental: every candidate not `unavailable` (its reason, empty for
/// those to evaluate) predicted one step ahead, one work item per (candidate, object) and one
/// per candidate for the unknown space in view. A candidate whose prediction throws is
/// kFailed with the reason; the others do not change.
[[nodiscard]] CandidateEvaluations EvaluateOneStep(const PlanContext& context, WorkerPool& pool, const Belief& belief,
                                                   const CameraPlace& from,
                                                   const std::vector<std::string>& unavailable);

/// Lookahead: every candidate not `unavailable` scored by its look-ahead tree (one work item
/// per candidate, seeded by PlannerConfig::seed, the step and its viewpoint id).
[[nodiscard]] CandidateEvaluations EvaluateByLookahead(const PlanContext& context, WorkerPool& pool,
                                                       const Belief& belief, const CameraPlace& from,
                                                       const std::vector<std::string>& unavailable);

}  // namespace nextview::planner
