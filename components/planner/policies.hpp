#pragma once
/// @file
/// The policies (paper V.D; random, incremental and lookahead for comparison): one free
/// function per strategy, each choosing among the evaluated candidates with the same
/// signature (Policy); PolicyFor gives the configured one.

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "components/planner/exploration_tour.hpp"
#include "components/planner/plan.hpp"
#include "components/planner/planner_config.hpp"
#include "components/planner/unknown_space.hpp"

namespace nextview::planner {

/// What a policy chooses from.
struct PolicyInput {
  const PlannerConfig& config;
  std::span<const Candidate> candidates{};
  /// The rows of Table II, in candidates' order.
  std::span<const CandidateEvaluation> rows{};
  /// Indices of the rows with status kOk, ascending. @pre not empty.
  std::span<const std::size_t> ok{};
  /// Where the camera stands.
  Eigen::Isometry3d X_world_from{Eigen::Isometry3d::Identity()};
  /// The candidate it stands at (nullopt: none) and the plan's travel costs
  /// (PlanInput::travel_cost; nullptr: MovementCost), for the exploration tour's costs.
  std::optional<std::size_t> from_candidate{};
  const Eigen::MatrixXd* travel_cost{nullptr};
  /// Moves made so far (the random policy's seed).
  int step{0};
  /// Every object satisfied, none skipped, and the plan explores with explore_until_m3: only
  /// unknown space holds up the termination (greedy's exploration tour).
  bool only_unknown_space_left{false};
  /// The plan's unknown space and, per candidate, what of it is in view
  /// (CandidateEvaluations::unknown_m3, in_sight): the exploration tour's input.
  const UnknownSpace& unknown;
  std::span<const double> unknown_m3{};
  std::span<const TourSight> in_sight{};
};

/// A policy's choice: the index of the chosen row (nullopt: none), and the tour planned
/// (row indices, the chosen one first; empty unless the exploration tour chose).
struct PolicyChoice {
  std::optional<std::size_t> chosen;
  std::vector<std::size_t> tour;
};

using Policy = PolicyChoice (*)(const PolicyInput& input);

/// The paper's one-step planner: the best Eq. 12 reward (first best in candidate order, so
/// ties do not depend on timing). With exploration_tour, once only unknown space is left:
/// the first view of the exploration tour (ExplorationTourOverCandidates) when it has one.
PolicyChoice ChooseGreedy(const PolicyInput& input);
/// A seeded uniform draw among the evaluated candidates (seed, step).
PolicyChoice ChooseRandom(const PolicyInput& input);
/// The next viewpoint around the table in incremental_direction, on the camera's ring (the
/// same height) when there is one.
PolicyChoice ChooseIncremental(const PolicyInput& input);
/// The best look-ahead value (first best in candidate order).
PolicyChoice ChooseLookahead(const PolicyInput& input);

/// The policy of a strategy.
Policy PolicyFor(Strategy strategy);

/// PlannerConfig::exploration_tour: the tour over the evaluated candidates `input.ok` (at
/// most tour_max_candidates of them, the most revealing), as row indices in visiting order;
/// empty when nothing is left to reveal.
/// @throws std::invalid_argument as CheapestExplorationTour.
std::vector<std::size_t> ExplorationTourOverCandidates(const PolicyInput& input);

}  // namespace nextview::planner
