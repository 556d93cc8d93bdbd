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

/// A bar per group with its 95% interval as an error bar (Fig. 6a/6b).
struct BarChart {
  std::string title, y_label;
  std::vector<std::string> labels;
  std::vector<double> values, half_widths;
};
/// Lines over iterations (Fig. 7a/7b); series of unequal lengths are fine.
struct LineChart {
  struct Series {
    std::string name;
    std::vector<double> x, y;
  };
  std::string title, x_label, y_label;
  std::vector<Series> series;
  /// Fixed y range when y_max > y_min (e.g. rates in [0, 1]); else from the data.
  double y_min{0.0}, y_max{0.0};
};
/// @throws std::runtime_error when the file cannot be written.
void WriteBarChart(const std::filesystem::path& path, const BarChart& chart);
void WriteLineChart(const std::filesystem::path& path, const LineChart& chart);

}  // namespace nextview::evaluator
