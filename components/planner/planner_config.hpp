#pragma once
/// @file
/// The planner's options (PlannerConfig, with its defaults and the one table that declares
/// them for YAML) and its strategies.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"

namespace nextview::planner {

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
  /// The exploration box (world frame; its bottom face is the table top). Not an option of
  /// the planner's: the world's workspace (world.workspace_*), which the node sets; the
  /// defaults are the default world's.
  Eigen::Vector3d workspace_min_world_m{-0.6, -0.4, 0.0};
  Eigen::Vector3d workspace_max_world_m{0.6, 0.4, 0.3};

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
