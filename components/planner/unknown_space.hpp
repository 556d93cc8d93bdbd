#pragma once
/// @file
/// Unknown space for exploration (beyond the paper): the samples of the exploration grid over
/// the workspace box that a view may still reveal, prepared once per plan
/// (PrepareUnknownSpace returns them as a value that the workers read const&), and what a
/// candidate has of them in sight (UnknownVolumeInView, a query that writes nothing).

#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "common/sim/camera.hpp"
#include "components/planner/belief.hpp"
#include "components/planner/exploration_tour.hpp"
#include "components/planner/occupancy.hpp"
#include "components/planner/plan.hpp"
#include "components/planner/planner_config.hpp"

namespace nextview::planner {

/// Whether a plan explores: an occupancy map and exploration_weight or explore_until_m3 on.
[[nodiscard]] bool ExplorationOn(const PlannerConfig& config, const OccupancyMap* occupancy);

/// What a view has of a point. in_view: in the frustum and range; open: that, on a sight
/// line not blocked by occupied space; front: open and at most exploration_reveal_depth_m
/// behind unknown space (what a view is expected to reveal).
struct Sight {
  bool in_view{false};
  bool open{false};
  bool front{false};
};

/// How the planner decides what a view has in sight: the left camera's intrinsics, the
/// range, the stereo pair's baseline and the exploration settings of `config`.
/// Keeps references to both: they must outlive it.
struct SightModel {
  const PlannerConfig& config;
  const sim::CameraIntrinsics& intrinsics;

  /// Whether the view (X_camera_world, p_world_eye: the left camera) has p_world in sight.
  /// Without `with_front`, Sight::front is not to be read (one test fewer). The inside of an
  /// object, surrounded by its occupied surface, is in no view's sight. With
  /// exploration_stereo_sight, of both cameras of the pair: stereo measures only what both
  /// see, the right camera's shadow and the strip of the left image outside the right one's
  /// stay unknown (the depth behind unknown space is the left camera's, along whose rays the
  /// scene model carves).
  [[nodiscard]] Sight Of(const Eigen::Isometry3d& X_camera_world, const Eigen::Vector3d& p_world_eye,
                         const Eigen::Vector3d& p_world, const OccupancyMap* occupancy, bool with_front) const;
};

/// An unknown sample that a view may still reveal, with the share it is expected to be
/// revealed with.
struct RevealableSample {
  Eigen::Vector3d p_world;
  double weight;
  std::size_t grid_index;  ///< into the exploration grid (TakenView::saw_through)
  bool unexplained;        ///< occupied space no object explains (not only unknown space)
};

/// One plan's unknown space (all empty when the plan does not explore).
struct UnknownSpace {
  std::vector<RevealableSample> revealable;
  /// The views taken (PlanInput::views_taken, and the view just taken), with what each saw
  /// through.
  std::vector<TakenView> taken_views;
  /// Unknown samples of the grid, revealable or not.
  std::size_t unknown_samples{0};
  /// Volume of one grid cell.
  double cell_m3{0.0};
  /// Grid cells of occupied space no object explains (PlannerConfig::exploration_unexplained_weight).
  std::size_t unexplained_cells{0};

  /// Unknown volume of the exploration box (Plan::unknown_workspace_m3).
  [[nodiscard]] double UnknownWorkspaceVolume() const { return static_cast<double>(unknown_samples) * cell_m3; }
};

/// The unknown (and unexplained occupied) samples of the exploration grid over input's map,
/// each with the share it is expected to be revealed with, and the views taken: the view just
/// taken (PlanInput::view_taken_here) marked with what it saw through and what was hidden
/// from it. Empty unless ExplorationOn.
[[nodiscard]] UnknownSpace PrepareUnknownSpace(const SightModel& sight, const Belief& belief, const PlanInput& input);

/// Unknown workspace volume the view from X_world_camera is expected to reveal: the
/// revealable samples of `space` in its sight, each with its weight (nothing where this very
/// view was taken already). `in_sight`, when given, receives the revealable samples
/// (indices into space.revealable) in the view's front (counted) and on its open sight lines
/// (for the exploration tour).
[[nodiscard]] double UnknownVolumeInView(const SightModel& sight, const UnknownSpace& space,
                                         const Eigen::Isometry3d& X_world_camera, const OccupancyMap* occupancy,
                                         TourSight* in_sight = nullptr);

}  // namespace nextview::planner
