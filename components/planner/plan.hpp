#pragma once
/// @file
/// What one plan is made from (PlanInput: the belief, the candidate viewpoints, the camera,
/// the occupancy map) and what it says (Plan: a row of Table II per candidate, the choice,
/// the termination).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/estimation/scene.hpp"
#include "components/planner/occupancy.hpp"

namespace nextview::planner {

/// A viewpoint the camera can be sent to.
struct Candidate {
  std::uint32_t viewpoint_id{0};
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};  ///< left optical frame
  /// false: never planned to, reported unreachable (a viewpoints file's `reachable: false`).
  bool reachable{true};
};

/// The same numbers as nextview_msgs/ViewpointEvaluation's STATUS_ constants.
enum class CandidateStatus : std::uint8_t { kOk = 0, kUnreachable = 1, kFailed = 2 };

/// What the planner predicts for one object from one candidate (expectations over the
/// object's components as the possible truths).
struct ObjectPrediction {
  estimation::InstanceId instance_id{0};
  /// Database features in view and facing the camera, before occlusion.
  double visible_features{0.0};
  /// Of those, not hidden by other hypotheses or occupied space.
  double unoccluded_features{0.0};
  double detection_probability{0.0};
  /// Eq. 13 bound after the move (transition noise), before any observation.
  double prior_entropy{0.0};
  /// Expected Eq. 13 bound after observing from this candidate.
  double expected_entropy{0.0};
};

/// One row of Table II.
struct CandidateEvaluation {
  std::uint32_t viewpoint_id{0};
  CandidateStatus status{CandidateStatus::kOk};
  /// Why the candidate was not evaluated (status != kOk).
  std::string reason;
  double cost{0.0};
  /// Expected total Eq. 13 bound after observing from here, nats.
  double expected_entropy{0.0};
  /// Current total entropy minus expected_entropy, nats (transition noise included).
  double value{0.0};
  /// Eq. 12: -alpha * expected_entropy - cost (+ exploration_weight * unknown_volume_m3).
  double reward{0.0};
  /// Unknown space in view (0 when exploration is off).
  double unknown_volume_m3{0.0};
  /// lookahead: the discounted value of Eq. 10 with this as the first move (in the value
  /// form, see README); other strategies: alpha * value - cost + exploration.
  double lookahead_value{0.0};
  std::vector<ObjectPrediction> objects;
};

/// A view taken, for exploration: the unknown space it saw through.
struct TakenView {
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  /// Per sample of the exploration grid (x, then y, then z, outermost to innermost, over the
  /// workspace box): kSawThrough where this view had it on an open sight line and left it
  /// unknown, kHiddenFromIt where it was in the view's frustum behind occupied space, 0
  /// elsewhere. Either way this view has nothing more to reveal there.
  std::vector<std::uint8_t> saw_through;
  static constexpr std::uint8_t kSawThrough = 1;
  static constexpr std::uint8_t kHiddenFromIt = 2;
};

/// What one plan is made from. Everything is read only; it must stay alive during Planner::MakePlan().
struct PlanInput {
  const estimation::Scene* belief{nullptr};
  std::span<const Candidate> candidates;
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  /// The viewpoint the camera stands at; 0: unknown (then matched by pose, 1 cm / 0.01 rad).
  std::uint32_t current_viewpoint_id{0};
  /// Moves made so far (for the step limit and the random policy's seed).
  int step{0};
  /// Optional occupied / unknown space.
  const OccupancyMap* occupancy{nullptr};
  /// The camera has just taken a view from X_world_camera (the loop plans after each
  /// measurement): unknown space it had in sight and left unknown is counted against being
  /// revealed (exploration, PlannerConfig::exploration_unrevealed_factor).
  bool view_taken_here{true};
  /// Exploration: the previous plan's Plan::views_taken (empty: none yet).
  std::span<const TakenView> views_taken;
  /// Optional: why the robot cannot reach a candidate now (reported unreachable with that
  /// reason); empty: it can. Called from the worker threads concurrently: it must be safe for that.
  std::function<std::string(const Candidate&)> unreachable_reason;
  /// Optional movement costs between candidates: (*travel_cost)(i, j) from candidates[i] to
  /// candidates[j] (e.g. measured travel times), in place of MovementCost's angle and
  /// distance. From a pose at no candidate the cost stays MovementCost.
  /// @pre square, of candidates.size() (Planner::MakePlan throws std::invalid_argument).
  const Eigen::MatrixXd* travel_cost{nullptr};
};

struct Plan {
  std::string strategy;
  std::vector<CandidateEvaluation> candidates;  ///< in the order of PlanInput::candidates
  /// 0 when terminating or when no candidate could be evaluated.
  std::uint32_t chosen_viewpoint_id{0};
  bool terminate{false};
  /// Why it terminates / why nothing was chosen (empty otherwise).
  std::string reason;
  /// Unknown volume of the exploration box now; -1 without exploration or occupancy.
  double unknown_workspace_m3{0.0};
  /// The most unknown volume one candidate would reveal (what explore_until_m3 is compared
  /// with); -1 without exploration or occupancy.
  double revealable_m3{0.0};
  /// Exploration grid cells holding occupied space that no object explains
  /// (PlannerConfig::exploration_unexplained_weight; 0 when that is off).
  std::size_t unexplained_cells{0};
  /// greedy with exploration_tour: the tour planned (viewpoint ids, the chosen one first);
  /// empty when the one-step reward chose.
  std::vector<std::uint32_t> tour;
  /// The views taken so far (exploration): pass them to the next plan
  /// (PlanInput::views_taken). Empty without exploration or occupancy.
  std::vector<TakenView> views_taken;
  /// Total Eq. 13 bound of the objects planned over, before moving.
  double current_entropy{0.0};
  /// Objects left out because they were invalid (e.g. "object 3 (instance 7): ...").
  std::vector<std::string> skipped_objects;
  double planning_ms{0.0};
};

}  // namespace nextview::planner
