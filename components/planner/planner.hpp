#pragma once
/// @file
/// The next-best-view planner's core (paper IV.C, V.D; issue 7): predicted observations per
/// candidate viewpoint and object hypothesis (visible database features, occlusion by the
/// other hypotheses and by occupied space, the measurement model), the expected Eq. 13
/// entropy after a virtual Bayes update, the Eq. 12 reward, and the policies greedy, random,
/// incremental and lookahead. No DDS: the node (planner_node.hpp) converts messages.
/// The model and its choices are in components/planner/README.md.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/estimation/config.hpp"
#include "common/estimation/scene.hpp"
#include "common/perception/measurement_model.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/database.hpp"
#include "components/planner/occupancy.hpp"

namespace nextview::planner {

class WorkerPool;

/// Every option of the planner, with its default; the node loads it from the `planner:`
/// section (nextview run --list prints them).
struct PlannerConfig {
  /// greedy (the paper's one-step planner), random, incremental, lookahead.
  std::string strategy{"greedy"};
  /// Eq. 12: R = -alpha E[h] - cost (Table II uses 2.0).
  double alpha{2.0};
  /// Movement cost = cost_per_rad * angle + cost_per_m * distance between the camera poses
  /// (angle: of the rotation between the two camera orientations).
  double cost_per_rad{1.0};
  double cost_per_m{1.0};
  /// Threads evaluating candidates (the result does not depend on it).
  int workers{1};
  std::uint64_t seed{1};
  /// Terminate after this many moves even when not every object is satisfied.
  int max_steps{10};
  /// Also evaluate (and allow choosing) the viewpoint the camera stands at. Off: a repeated
  /// view brings no independent information, so it is reported unreachable.
  bool allow_stay{false};
  /// Viewpoint ids never to go to (reported unreachable).
  std::vector<std::string> unreachable_viewpoints;
  /// incremental: +1 counter-clockwise (seen from above), -1 clockwise.
  int incremental_direction{1};

  // lookahead (Eq. 10; beyond the paper)
  int lookahead_horizon{2};
  double discount{0.9};
  /// Observation outcomes per (belief, action) carried to the next level: 1 is the most
  /// likely outcome (no randomness), more are seeded samples of (true component, detected).
  int outcome_samples{1};

  /// Entropy reduced below the satisfaction threshold (estimation entropy_threshold) counts
  /// as value, as in the paper's Eq. 12; false: a satisfied object has nothing left to gain
  /// (with exploration, moves then go where unknown or unsatisfied things are).
  bool value_below_threshold{true};

  // exploration (beyond the paper: its stated future work)
  /// Reward per m^3 of unknown space in a candidate's view (0: off, the paper's planner).
  double exploration_weight{0.0};
  /// Do not terminate while some candidate would still reveal more unknown workspace than
  /// this (m^3): the space where undiscovered objects may hide; 0: off (the paper's
  /// termination). Needs the OctoMap.
  double explore_until_m3{0.0};
  /// Grid spacing of the unknown-space samples over the workspace box.
  double exploration_grid_m{0.04};
  /// A view reveals unknown space only this deep behind the first unknown cell on a sight
  /// line (inside the workspace box): what lies further in stays hidden behind it (stereo
  /// sees surfaces). 0: every unknown sample not behind occupied space counts.
  double exploration_reveal_depth_m{0.0};
  /// Unknown space is in a view's sight only where both cameras of the stereo pair see it
  /// (camera_baseline_m apart): stereo measures nothing else. false: the left camera alone.
  bool exploration_stereo_sight{true};
  /// Unknown space counts only where nothing straight below it down to the table was seen
  /// free, tested at this step: objects stand on the table or on each other, so an
  /// undiscovered one cannot fill unknown space above free space. 0: no test.
  double exploration_support_step_m{0.0};
  /// What unknown space is still expected to be revealed for, after each view taken that had
  /// it on an open sight line and left it unknown (stereo found no surface behind it); by
  /// that same view again: nothing.
  double exploration_unrevealed_factor{0.5};
  /// Occupied space that no object hypothesis explains (a surface stereo saw where the
  /// recognizer found no object: most often one seen too little to be recognised) counts,
  /// per exploration grid cell that holds some, as this many unknown cells: it is where an
  /// undiscovered object is most likely. 0: off (only unknown space is explored). It is
  /// discounted by exploration_unrevealed_factor per view that had it in sight, as unknown
  /// space is.
  double exploration_unexplained_weight{0.0};
  /// Occupied space within this of an object component's bounding sphere is that object's.
  double unexplained_margin_m{0.02};
  /// Occupied space lower than this above the table is the table's (stereo's noise on it).
  double unexplained_min_height_m{0.02};
  /// Occupied space within this of the workspace box's sides is not counted: the table's
  /// edges, where stereo's depth jumps put stray points.
  double unexplained_edge_margin_m{0.08};
  /// Occupied space counts only when nothing straight below it down to the table was seen
  /// free (tested every this many m): objects stand on the table or on each other, while
  /// stereo's mismatches against the background float above space the rays to the table
  /// carved. 0: no test.
  double unexplained_support_step_m{0.02};
  /// A grid cell counts only with at least this many occupied map cells in it.
  int unexplained_min_cells{2};
  /// greedy, once every object is satisfied and only unknown space holds up the termination:
  /// go to the first view of the cheapest tour (movement cost) after which, by the views'
  /// predicted reveals, no candidate would reveal more than explore_until_m3. Off: the view
  /// of the best one-step reward (which jumps across the table to the most revealing view).
  bool exploration_tour{false};
  /// The tour is planned over at most this many candidates (those with the most to reveal;
  /// exact search over their subsets, 2^n).
  int tour_max_candidates{12};
  /// Share of the unknown space deeper than exploration_reveal_depth_m on a candidate's open
  /// sight lines that the tour expects it to reveal later (it comes to the front as the
  /// space before it is revealed); 0: only its front now.
  double tour_deep_share{0.0};
  /// Share of the unknown space in a taken view's front that the tour expects it to leave
  /// unknown (stereo finds no surface behind some of it: texture-poor or dark faces), per view
  /// that has it in front; 0: a view reveals its front whole.
  double tour_front_left_share{0.0};
  /// Choose the first move by the summed cost of its cheapest tours for deep shares 0,
  /// tour_deep_share and twice that (at most 1): what will come to the front is uncertain.
  /// The tour shown is tour_deep_share's.
  bool tour_hedge{false};
  /// The tour's cost also charges this per m^3 of unknown space still worth revealing after
  /// each of its views (by its predicted reveals): 0 is the cheapest tour, which goes to the
  /// neighbour first; above 0 it reveals early, where undiscovered objects may be found, at
  /// some movement cost (a fewer-views tour that jumps).
  double tour_left_cost_per_m3{0.0};
  /// The tour's cost also charges this per m^3 of unexplained occupied space
  /// (exploration_unexplained_weight: its cells count that many times a cell's volume)
  /// still to be seen after each of its views, in place of tour_left_cost_per_m3: a likely
  /// undiscovered object is worth finding early.
  double tour_unexplained_left_cost_per_m3{0.0};
  /// First moves whose tours cost at most this much more than the cheapest one's (the two
  /// neighbours of the ring, mostly; with tour_hedge, summed over its deep shares) are tied,
  /// and the one that reveals the most now goes first. 0: the cheapest (ties: candidate
  /// order). Measured: objects found sooner, but the way after costs more (README).
  double tour_tie_margin{0.0};
  double workspace_half_x_m{0.6};
  double workspace_half_y_m{0.4};
  double workspace_height_m{0.3};

  // predicted observation
  sim::StereoCameraConfig camera;  ///< camera_*: intrinsics of the left camera
  double max_range_m{3.0};
  double min_feature_size_px{2.5};
  double max_view_angle_rad{1.2};
  /// Shapes are shrunk by this before the ray test, so stacked neighbours do not hide the
  /// touching face's rim.
  double occlusion_shrink_m{0.003};
  /// Sight lines tested per (object component, candidate): a deterministic subsample of the
  /// visible features (every k-th) stands for all of them.
  int occlusion_rays{48};
  /// Sight lines through the occupancy map end this far before the feature (its own voxels).
  double occupancy_end_margin_m{0.03};
  /// Components lighter than this are not enumerated as "the true one" (they count as
  /// not detected: their share of the expectation keeps the prior entropy).
  double min_outcome_weight{1e-3};
  /// Class evidence (nats of log-likelihood ratio) per matched feature that tells the true
  /// class from another: a feature whose descriptor the other class lacks counts 1, a shared
  /// (grey-identical) one counts colour_discrimination when the colours differ, else 0.
  double class_evidence_per_feature{0.25};
  double colour_discrimination{0.8};
  /// Predicted class likelihoods keep at least this share per class (recognizer confusion).
  double class_likelihood_floor{0.02};

  template <class V>
  void Visit(V& v);
  /// @throws config::ConfigError naming the field.
  void Validate() const;
  /// unreachable_viewpoints as numbers. @pre Validate() passed.
  [[nodiscard]] std::vector<std::uint32_t> UnreachableIds() const;
};

enum class Strategy { kGreedy, kRandom, kIncremental, kLookahead };
/// @throws config::ConfigError for an unknown name.
Strategy ParseStrategy(const std::string& name);

/// A viewpoint the camera can be sent to.
struct Candidate {
  std::uint32_t viewpoint_id{0};
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};  ///< left optical frame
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

/// What one plan is made from. Everything is read only; it must stay alive during Plan().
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
  /// Optional: false for a candidate the robot cannot reach now (reported unreachable).
  /// Called from the worker threads concurrently: it must be safe for that.
  std::function<bool(const Candidate&)> reachable;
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

/// The planner. Construct once (it keeps its worker threads and per-class tables).
/// Thread-safety: Plan() is called from one thread at a time.
class Planner {
 public:
  /// @throws config::ConfigError for a bad config, perception::ModelError for a bad model.
  Planner(PlannerConfig config, estimation::EstimationConfig estimation, perception::MeasurementModel model,
          const sim::ObjectDatabase& database);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Evaluates every candidate and picks one by the configured strategy. Never throws for bad
  /// input: invalid objects are skipped (Plan::skipped_objects), a candidate that cannot be
  /// evaluated gets status kFailed with the reason; the others' scores do not change.
  /// @pre input.belief != nullptr.
  Plan MakePlan(const PlanInput& input);

  [[nodiscard]] const PlannerConfig& config() const { return config_; }
  [[nodiscard]] const estimation::EstimationConfig& estimation_config() const { return estimation_; }

  struct Impl;

 private:
  PlannerConfig config_;
  estimation::EstimationConfig estimation_;
  perception::MeasurementModel model_;
  const sim::ObjectDatabase& database_;
  Strategy strategy_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<Impl> impl_;
};

/// What a candidate has in sight for the exploration tour: indices of unknown samples in its
/// front (what it is expected to reveal now) and on its open sight lines (front included or
/// not: both count as open).
struct TourSight {
  std::vector<std::uint32_t> front;
  std::vector<std::uint32_t> open;
};
/// How the tour imagines views taken (PlannerConfig exploration_*).
struct TourModel {
  double until_m3{0.0};
  double unrevealed_factor{0.5};
  /// Share of a sample in a taken view's front that the view leaves unknown (0: it reveals
  /// its front whole), per such view.
  double front_left_share{0.0};
  /// One or more: the first move is chosen by its cheapest tours' summed cost over them.
  std::vector<double> deep_shares{0.0};
  /// Charged per m^3 left worth revealing after each view (PlannerConfig::tour_left_cost_per_m3).
  double left_cost_per_m3{0.0};
  /// Per sample, charged per m^3 of it left after each view instead of left_cost_per_m3
  /// (unexplained occupied space is more urgent than unknown space); empty: left_cost_per_m3.
  std::vector<double> sample_left_cost_per_m3;
  /// First moves whose tours cost at most this more than the cheapest are tied, and the one
  /// with the highest first_move_preference goes first (0: the cheapest, as without it).
  double tie_margin{0.0};
  /// Per candidate (empty: none): what it is preferred by among tied first moves.
  std::vector<double> first_move_preference;
};

/// The cheapest tour for exploration (PlannerConfig::exploration_tour): an order of some of
/// n candidates, starting from the camera, after which no candidate has `until_m3` or more
/// left to reveal. A candidate taken reveals the samples in its front (each sample's expected
/// volume in `sample_m3`) and leaves unrevealed_factor of those deeper on its open sight lines;
/// a candidate not taken would reveal its front and deep_share of its deeper samples. Exact
/// over subsets (n <= 16): the cheapest such tour, then the one with fewer views, then the
/// first found; its cost is the movement plus left_cost_per_m3 times the volume left worth
/// revealing after each of its views (0: movement only). With several deep shares: the first
/// move whose cheapest tours cost least summed over them, and its tour for the middle share.
/// First moves within tie_margin of the cheapest are tied: the highest first_move_preference
/// of them goes first.
/// Returns candidate indices in visiting order; empty when nothing is left.
/// @throws std::invalid_argument for sizes that do not match, n outside 1..16, a sample
///   index out of range, no deep share, or a negative or non-finite left cost.
std::vector<std::size_t> CheapestExplorationTour(std::span<const double> cost_from_camera,
                                                 const std::vector<std::vector<double>>& cost_between,
                                                 const std::vector<TourSight>& sight, std::span<const double> sample_m3,
                                                 const TourModel& model);

/// Movement cost between two camera poses (PlannerConfig::cost_per_rad / cost_per_m).
double MovementCost(const PlannerConfig& config, const Eigen::Isometry3d& X_world_from,
                    const Eigen::Isometry3d& X_world_to);

template <class V>
void PlannerConfig::Visit(V& v) {
  using config::OneOf;
  using config::Range;
  v("strategy", strategy, "viewpoint selection: greedy (paper), random, incremental, lookahead",
    OneOf{{"greedy", "random", "incremental", "lookahead"}});
  v("alpha", alpha, "Eq. 12 weight of the expected entropy against the movement cost", Range<double>{0.0, 1e6});
  v("cost_per_rad", cost_per_rad, "movement cost per radian of camera rotation", Range<double>{0.0, 1e6});
  v("cost_per_m", cost_per_m, "movement cost per metre of camera travel", Range<double>{0.0, 1e6});
  v("workers", workers, "threads evaluating candidates (the plan does not depend on it)", Range<int>{1, 256});
  v("seed", seed, "seed of the random policy and of sampled lookahead outcomes",
    Range<std::uint64_t>{0, ~std::uint64_t{0}});
  v("max_steps", max_steps, "terminate after this many moves", Range<int>{0, 100000});
  v("allow_stay", allow_stay, "evaluate and allow the current viewpoint too");
  v("unreachable_viewpoints", unreachable_viewpoints, "viewpoint ids never to go to (reported unreachable)");
  v("incremental_direction", incremental_direction, "incremental: +1 counter-clockwise, -1 clockwise",
    Range<int>{-1, 1});
  v("lookahead_horizon", lookahead_horizon, "lookahead: moves planned ahead (Eq. 10)", Range<int>{1, 3});
  v("discount", discount, "lookahead: discount gamma of later moves (Eq. 10)", Range<double>{0.0, 1.0});
  v("outcome_samples", outcome_samples,
    "lookahead: outcomes followed per move; 1: the most likely one, more: seeded samples", Range<int>{1, 16});
  v("value_below_threshold", value_below_threshold,
    "entropy reduced below the satisfaction threshold counts as value (Eq. 12 as the paper)");
  v("exploration_weight", exploration_weight, "reward per m^3 of unknown space in view (0: off, as the paper)",
    Range<double>{0.0, 1e9});
  v("explore_until_m3", explore_until_m3,
    "do not terminate while a candidate would reveal more unknown workspace than this (m^3; 0: off, as the paper)",
    Range<double>{0.0, 100.0});
  v("exploration_grid_m", exploration_grid_m, "spacing of the unknown-space samples (m)", Range<double>{0.005, 1.0});
  v("exploration_reveal_depth_m", exploration_reveal_depth_m,
    "a view reveals unknown space this deep behind a sight line's first unknown cell (m; 0: unlimited)",
    Range<double>{0.0, 10.0});
  v("exploration_stereo_sight", exploration_stereo_sight,
    "exploration: unknown space is in sight only where both stereo cameras see it (false: the left one)");
  v("exploration_support_step_m", exploration_support_step_m,
    "exploration: unknown space counts only when nothing below it down to the table was seen free, tested at this "
    "step (m; 0: no test)",
    Range<double>{0.0, 1.0});
  v("exploration_unrevealed_factor", exploration_unrevealed_factor,
    "share of unknown space still expected to be revealed after each view that saw through it and left it unknown",
    Range<double>{0.0, 1.0});
  v("exploration_unexplained_weight", exploration_unexplained_weight,
    "exploration: a grid cell of occupied space no object explains counts as this many unknown cells (0: off)",
    Range<double>{0.0, 1e6});
  v("unexplained_margin_m", unexplained_margin_m,
    "exploration: occupied space this close to an object component's bounding sphere is the object's (m)",
    Range<double>{0.0, 1.0});
  v("unexplained_min_height_m", unexplained_min_height_m,
    "exploration: occupied space lower than this above the table is the table's (m)", Range<double>{0.0, 1.0});
  v("unexplained_edge_margin_m", unexplained_edge_margin_m,
    "exploration: occupied space this close to the workspace box's sides is not counted (m)", Range<double>{0.0, 1.0});
  v("unexplained_support_step_m", unexplained_support_step_m,
    "exploration: occupied space counts only when nothing below it down to the table was seen free, tested at this "
    "step (m; 0: no test)",
    Range<double>{0.0, 1.0});
  v("unexplained_min_cells", unexplained_min_cells,
    "exploration: occupied map cells a grid cell needs to count as unexplained", Range<int>{1, 1000});
  v("exploration_tour", exploration_tour,
    "greedy: once every object is satisfied, go to the first view of the cheapest tour that leaves nothing to reveal");
  v("tour_max_candidates", tour_max_candidates, "exploration tour: candidates planned over (exact, 2^n subsets)",
    Range<int>{1, 16});
  v("tour_deep_share", tour_deep_share,
    "exploration tour: share of the unknown space deeper on a candidate's sight lines expected to be revealed later",
    Range<double>{0.0, 1.0});
  v("tour_front_left_share", tour_front_left_share,
    "exploration tour: share of the unknown space in a taken view's front expected to stay unknown",
    Range<double>{0.0, 1.0});
  v("tour_hedge", tour_hedge,
    "exploration tour: choose the first move by its tours' summed cost for deep shares 0, tour_deep_share and twice "
    "it");
  v("tour_left_cost_per_m3", tour_left_cost_per_m3,
    "exploration tour: cost charged per m^3 of unknown space left after each of its views (0: the cheapest tour)",
    Range<double>{0.0, 1e6});
  v("tour_unexplained_left_cost_per_m3", tour_unexplained_left_cost_per_m3,
    "exploration tour: cost charged per m^3 of unexplained occupied space left after each of its views",
    Range<double>{0.0, 1e9});
  v("tour_tie_margin", tour_tie_margin,
    "exploration tour: first moves within this cost of the cheapest tour's are tied, the most revealing goes first",
    Range<double>{0.0, 1e6});
  v("workspace_half_x_m", workspace_half_x_m, "exploration box: half length along world x (m)",
    Range<double>{0.01, 10.0});
  v("workspace_half_y_m", workspace_half_y_m, "exploration box: half width along world y (m)",
    Range<double>{0.01, 10.0});
  v("workspace_height_m", workspace_height_m, "exploration box: height above the table (m)", Range<double>{0.01, 10.0});
  config::Prefixed<V> cam{v, "camera_"};
  camera.Visit(cam);
  v("max_range_m", max_range_m, "predicted observation: features further away are not seen (m)",
    Range<double>{0.05, 100.0});
  v("min_feature_size_px", min_feature_size_px, "predicted observation: smallest projected SIFT diameter (px)",
    Range<double>{0.0, 100.0});
  v("max_view_angle_rad", max_view_angle_rad, "predicted observation: most oblique view of a feature (rad)",
    Range<double>{0.0, 1.5708});
  v("occlusion_shrink_m", occlusion_shrink_m, "occluding shapes are shrunk by this (m)", Range<double>{0.0, 0.1});
  v("occlusion_rays", occlusion_rays, "sight lines tested per object component and candidate", Range<int>{1, 100000});
  v("occupancy_end_margin_m", occupancy_end_margin_m,
    "sight lines through the occupancy map stop this short of the feature (m)", Range<double>{0.0, 1.0});
  v("min_outcome_weight", min_outcome_weight, "lighter components are not enumerated as outcomes",
    Range<double>{0.0, 0.5});
  v("class_evidence_per_feature", class_evidence_per_feature,
    "nats of class evidence per matched feature that tells two classes apart", Range<double>{0.0, 100.0});
  v("colour_discrimination", colour_discrimination,
    "share of a grey-identical feature's evidence that colour gives when two classes differ in colour",
    Range<double>{0.0, 1.0});
  v("class_likelihood_floor", class_likelihood_floor, "least predicted class likelihood per class",
    Range<double>{0.0, 0.5});
}

}  // namespace nextview::planner
