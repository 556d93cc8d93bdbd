#pragma once
/// @file
/// What planner/viewpoint_markers shows, as plain geometry: after a plan, every candidate
/// viewpoint as the frustum of the camera the planner predicts with, coloured by its reward in
/// that plan, the chosen one highlighted, and a label "id: reward". The node turns this into
/// visualization_msgs/MarkerArray (LINE_LIST and TEXT_VIEW_FACING).

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/sim/camera.hpp"
#include "components/planner/plan.hpp"

namespace nextview::planner {

struct Rgb {
  double r{0}, g{0}, b{0};
};

/// The colour map of rewards: `normalised` 0 (the plan's lowest reward) to 1 (its highest),
/// linear in RGB from blue (0.15, 0.35, 1.0) to red (1.0, 0.3, 0.1); clamped to [0, 1].
Rgb RewardColour(double normalised);
/// Candidates not evaluated (unreachable, failed): grey.
inline constexpr Rgb kNotEvaluatedColour{0.55, 0.55, 0.55};
/// The chosen candidate: green, apart from the colour map.
inline constexpr Rgb kChosenColour{0.1, 0.95, 0.2};

struct FrustumStyle {
  /// Distance from the optical centre to the drawn image rectangle (m).
  double depth_m{0.1};
  double line_width_m{0.003};
  /// The chosen candidate's lines.
  double chosen_line_width_m{0.009};
  /// The label's height above the optical centre (world z, m).
  double label_height_m{0.03};
};

/// A frustum as 8 line segments (16 points, pairs, world frame): the 4 edges from the optical
/// centre to the image's corners (pixel edges, -0.5 .. width - 0.5) at depth_m along the
/// optical axis, then the 4 edges of the image rectangle there (top, right, bottom, left).
std::vector<Eigen::Vector3d> FrustumLines(const Eigen::Isometry3d& X_world_camera,
                                          const sim::CameraIntrinsics& intrinsics, double depth_m);

struct ViewpointGlyph {
  std::uint32_t viewpoint_id{0};
  CandidateStatus status{CandidateStatus::kOk};
  bool chosen{false};
  double reward{0.0};
  /// (reward - lowest) / (highest - lowest) over the plan's kOk candidates (1 when they are
  /// all equal); -1 when this one is not kOk.
  double normalised_reward{-1.0};
  /// kChosenColour, else RewardColour(normalised_reward), else kNotEvaluatedColour.
  Rgb colour;
  double line_width_m{0.0};
  /// FrustumLines of the candidate's pose.
  std::vector<Eigen::Vector3d> lines_world_m;
  Eigen::Vector3d label_world_m{Eigen::Vector3d::Zero()};
  /// "id: reward" ("5: -3.21"); not evaluated: "5: unreachable", "5: failed".
  std::string label;
};

/// One glyph per row of `plan` (in its order) whose viewpoint is among `candidates` (the
/// PlanInput's: their poses).
std::vector<ViewpointGlyph> MakeViewpointGlyphs(const Plan& plan, std::span<const Candidate> candidates,
                                                const sim::CameraIntrinsics& intrinsics,
                                                const FrustumStyle& style = {});

}  // namespace nextview::planner
