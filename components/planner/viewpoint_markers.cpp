#include "components/planner/viewpoint_markers.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace nextview::planner {

Rgb RewardColour(double normalised) {
  const double t = std::clamp(normalised, 0.0, 1.0);
  constexpr Rgb kLow{0.15, 0.35, 1.0}, kHigh{1.0, 0.3, 0.1};
  return {kLow.r + t * (kHigh.r - kLow.r), kLow.g + t * (kHigh.g - kLow.g), kLow.b + t * (kHigh.b - kLow.b)};
}

std::vector<Eigen::Vector3d> FrustumLines(const Eigen::Isometry3d& X_world_camera,
                                          const sim::CameraIntrinsics& intrinsics, double depth_m) {
  const auto corner = [&](double u, double v) {
    return X_world_camera * Eigen::Vector3d((u - intrinsics.cx) / intrinsics.fx * depth_m,
                                            (v - intrinsics.cy) / intrinsics.fy * depth_m, depth_m);
  };
  const double left = -0.5, right = intrinsics.width - 0.5, top = -0.5, bottom = intrinsics.height - 0.5;
  const Eigen::Vector3d corners[4] = {corner(left, top), corner(right, top), corner(right, bottom),
                                      corner(left, bottom)};
  const Eigen::Vector3d apex = X_world_camera.translation();
  std::vector<Eigen::Vector3d> lines;
  for (const auto& c : corners) lines.insert(lines.end(), {apex, c});
  for (int i = 0; i < 4; ++i) lines.insert(lines.end(), {corners[i], corners[(i + 1) % 4]});
  return lines;
}

std::vector<ViewpointGlyph> MakeViewpointGlyphs(const Plan& plan, std::span<const Candidate> candidates,
                                                const sim::CameraIntrinsics& intrinsics, const FrustumStyle& style) {
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  for (const auto& e : plan.candidates)
    if (e.status == CandidateStatus::kOk) {
      lowest = std::min(lowest, e.reward);
      highest = std::max(highest, e.reward);
    }
  std::vector<ViewpointGlyph> glyphs;
  for (const auto& e : plan.candidates) {
    const auto candidate = std::find_if(candidates.begin(), candidates.end(),
                                        [&](const Candidate& c) { return c.viewpoint_id == e.viewpoint_id; });
    if (candidate == candidates.end()) continue;
    ViewpointGlyph g;
    g.viewpoint_id = e.viewpoint_id;
    g.status = e.status;
    g.chosen = plan.chosen_viewpoint_id != 0 && e.viewpoint_id == plan.chosen_viewpoint_id;
    g.reward = e.reward;
    char label[64];
    if (e.status == CandidateStatus::kOk) {
      g.normalised_reward = highest > lowest ? (e.reward - lowest) / (highest - lowest) : 1.0;
      g.colour = RewardColour(g.normalised_reward);
      std::snprintf(label, sizeof label, "%u: %.2f", static_cast<unsigned>(e.viewpoint_id), e.reward);
    } else {
      g.colour = kNotEvaluatedColour;
      std::snprintf(label, sizeof label, "%u: %s", static_cast<unsigned>(e.viewpoint_id),
                    e.status == CandidateStatus::kUnreachable ? "unreachable" : "failed");
    }
    g.label = label;
    if (g.chosen) g.colour = kChosenColour;
    g.line_width_m = g.chosen ? style.chosen_line_width_m : style.line_width_m;
    g.lines_world_m = FrustumLines(candidate->X_world_camera, intrinsics, style.depth_m);
    g.label_world_m = candidate->X_world_camera.translation() + Eigen::Vector3d(0.0, 0.0, style.label_height_m);
    glyphs.push_back(std::move(g));
  }
  return glyphs;
}

}  // namespace nextview::planner
