#pragma once
/// @file
/// Figures of the scene model, as in the paper's Fig. 5: the 97% covariance ellipses of every
/// mixture component projected on the table (top view, x-y) and from the side (x-z), with
/// the true objects' outlines and the camera's viewpoints. OpenCV draws them (only here).

#include <filesystem>
#include <string>
#include <vector>

#include "common/estimation/scene.hpp"
#include "common/sim/camera.hpp"
#include "components/evaluator/metrics.hpp"

namespace nextview::evaluator {

struct PlotView {
  std::vector<sim::Viewpoint> viewpoints;  ///< drawn as small markers, `current` highlighted
  std::uint32_t current_viewpoint{0};
  std::string title;
};

/// Writes a PNG with the two projections side by side. @throws std::runtime_error when the
/// file cannot be written.
void WriteCovariancePlot(const std::filesystem::path& path, const estimation::Scene& scene,
                         const std::vector<TrueObject>& truth, const sim::ObjectDatabase& db, const PlotView& view);

}  // namespace nextview::evaluator
