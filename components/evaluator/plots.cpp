#include "components/evaluator/plots.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace nextview::evaluator {
namespace {

constexpr double kPxPerM = 900.0;      // 0.9 px per mm
constexpr double kHalfWidthM = 0.45;   // world x range of each panel
constexpr double kHalfHeightM = 0.35;  // world y (top) range; side view: z in [-0.05, 0.65 * ...]
constexpr int kPanelW = static_cast<int>(2 * kHalfWidthM * kPxPerM);
constexpr int kPanelH = static_cast<int>(2 * kHalfHeightM * kPxPerM);
constexpr int kTitleH = 28;
/// chi^2 (2 dof) 97% quantile: the ellipse holds 97% of the projected component.
constexpr double kChi2Two97 = 7.0131;

cv::Scalar ClassColour(estimation::ClassId id) {
  // Well-spread hues from the golden angle; BGR.
  const double hue = std::fmod(id * 137.508, 360.0);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue / 2.0, 200, 210)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

/// Panel pixel of a world point: top view uses (x, y), side view (x, z).
cv::Point2d ToPixel(const Eigen::Vector3d& p, bool side, int x0) {
  const double u = x0 + (p.x() + kHalfWidthM) * kPxPerM;
  const double v = side ? kTitleH + kPanelH - (p.z() + 0.05) * kPxPerM : kTitleH + (kHalfHeightM - p.y()) * kPxPerM;
  return {u, v};
}

void DrawEllipse(cv::Mat& image, const Eigen::Vector2d& mean_px, const Eigen::Matrix2d& cov_px,
                 const cv::Scalar& colour, double alpha) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov_px);
  const Eigen::Vector2d axes = (eig.eigenvalues().cwiseMax(0.0) * kChi2Two97).cwiseSqrt().cwiseMax(1.0);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  const double angle_deg = std::atan2(major.y(), major.x()) * 180.0 / estimation::kPi;
  cv::Mat overlay = image.clone();
  cv::ellipse(overlay, cv::Point2d(mean_px.x(), mean_px.y()), cv::Size2d(axes(1), axes(0)), angle_deg, 0, 360, colour,
              cv::FILLED, cv::LINE_AA);
  cv::addWeighted(overlay, 0.25 + 0.5 * alpha, image, 0.75 - 0.5 * alpha, 0.0, image);
  cv::ellipse(image, cv::Point2d(mean_px.x(), mean_px.y()), cv::Size2d(axes(1), axes(0)), angle_deg, 0, 360, colour, 1,
              cv::LINE_AA);
}

void DrawPanel(cv::Mat& image, bool side, int x0, const estimation::Scene& scene, const std::vector<TrueObject>& truth,
               const sim::ObjectDatabase& db, const PlotView& view) {
  cv::rectangle(image, cv::Rect(x0, kTitleH, kPanelW, kPanelH), cv::Scalar(245, 245, 245), cv::FILLED);
  // Table outline (top) / table top line (side).
  if (side) {
    cv::line(image, ToPixel({-kHalfWidthM, 0, 0}, true, x0), ToPixel({kHalfWidthM, 0, 0}, true, x0),
             cv::Scalar(120, 120, 120), 1);
  }
  // True objects: outlines of their shapes' corners (boxes) or bounding boxes (cylinders).
  for (const auto& t : truth) {
    const auto* c = db.Find(t.class_name);
    if (!c) continue;
    const auto& s = c->shape;
    const Eigen::Vector3d h = s.kind == estimation::ObjectShape::Kind::kBox
                                  ? s.half_extents_m
                                  : Eigen::Vector3d(s.radius_m, s.radius_m, 0.5 * s.height_m);
    std::vector<cv::Point> corners;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d p(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
      const auto px = ToPixel(t.X_world_object * p, side, x0);
      corners.emplace_back(static_cast<int>(std::lround(px.x)), static_cast<int>(std::lround(px.y)));
    }
    std::vector<cv::Point> hull;
    cv::convexHull(corners, hull);
    cv::polylines(image, hull, true, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  }
  // Mixture components: 97% ellipses of the projected translation marginal.
  const int a = 0, b = side ? 2 : 1;
  for (const auto& object : scene.objects) {
    for (const auto& component : object.belief.components) {
      const auto& g = component.gaussian;
      Eigen::Matrix2d cov;
      cov << g.covariance(a, a), g.covariance(a, b), g.covariance(b, a), g.covariance(b, b);
      cov *= kPxPerM * kPxPerM;
      const auto px = ToPixel(g.mean.head<3>(), side, x0);
      DrawEllipse(image, {px.x, px.y}, cov, ClassColour(component.class_id), std::clamp(component.weight, 0.0, 1.0));
    }
    if (!object.belief.components.empty()) {
      const auto best = MostProbable(object.belief);
      const auto px = ToPixel(best.component.gaussian.mean.head<3>(), side, x0);
      const auto* c = db.Find(best.class_id);
      cv::putText(image, c ? c->name : std::to_string(best.class_id), cv::Point2d(px.x + 6, px.y - 6),
                  cv::FONT_HERSHEY_SIMPLEX, 0.32, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }
  if (!side) {  // viewpoints around the table, clipped to the panel
    for (const auto& vp : view.viewpoints) {
      Eigen::Vector3d p = vp.X_world_camera.translation();
      const double scale = std::min({1.0, (kHalfWidthM - 0.02) / std::max(std::abs(p.x()), 1e-9),
                                     (kHalfHeightM - 0.02) / std::max(std::abs(p.y()), 1e-9)});
      p.head<2>() *= scale;
      const bool current = vp.id == view.current_viewpoint;
      cv::circle(image, ToPixel(p, false, x0), current ? 7 : 4,
                 current ? cv::Scalar(0, 0, 220) : cv::Scalar(90, 90, 90), current ? cv::FILLED : 1, cv::LINE_AA);
      cv::putText(image, std::to_string(vp.id), ToPixel(p, false, x0) + cv::Point2d(8, 4), cv::FONT_HERSHEY_SIMPLEX,
                  0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    }
  }
  cv::putText(image, side ? "side view (x-z)" : "top view (x-y)", cv::Point(x0 + 6, kTitleH + 16),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

void WriteCovariancePlot(const std::filesystem::path& path, const estimation::Scene& scene,
                         const std::vector<TrueObject>& truth, const sim::ObjectDatabase& db, const PlotView& view) {
  cv::Mat image(kTitleH + kPanelH, 2 * kPanelW + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawPanel(image, false, 0, scene, truth, db, view);
  DrawPanel(image, true, kPanelW + 10, scene, truth, db, view);
  cv::putText(image, view.title, cv::Point(6, 19), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(path.string(), image)) throw std::runtime_error(path.string() + ": cannot write the plot");
}

namespace {

constexpr int kChartW = 640, kChartH = 420, kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;

const cv::Scalar kSeriesColours[] = {{200, 90, 30},   {240, 180, 120}, {60, 170, 60},
                                     {150, 220, 150}, {30, 30, 200},   {140, 140, 240}};
constexpr int kColourCount = 6;

struct Axes {
  double y_min, y_max;
  int Y(double v) const {
    return kTop + static_cast<int>(std::lround((y_max - v) / (y_max - y_min) * (kChartH - kTop - kBottom)));
  }
};

Axes DrawFrame(cv::Mat& image, const std::string& title, const std::string& y_label, double y_min, double y_max) {
  if (!(y_max > y_min)) y_max = y_min + 1.0;
  const Axes axes{y_min, y_max};
  cv::putText(image, title, cv::Point(kLeft, 24), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::line(image, {kLeft, kTop}, {kLeft, kChartH - kBottom}, cv::Scalar(0, 0, 0), 1);
  cv::line(image, {kLeft, kChartH - kBottom}, {kChartW - kRight, kChartH - kBottom}, cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 5; ++i) {
    const double v = y_min + (y_max - y_min) * i / 5.0;
    const int y = axes.Y(v);
    cv::line(image, {kLeft - 4, y}, {kChartW - kRight, y}, cv::Scalar(225, 225, 225), 1);
    cv::putText(image, cv::format("%.2f", v), cv::Point(6, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
  }
  cv::putText(image, y_label, cv::Point(6, kTop - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return axes;
}

void Save(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw std::runtime_error(path.string() + ": cannot write the chart");
}

}  // namespace

void WriteBarChart(const std::filesystem::path& path, const BarChart& chart) {
  cv::Mat image(kChartH, kChartW, CV_8UC3, cv::Scalar(255, 255, 255));
  double y_max = 0.0;
  for (std::size_t i = 0; i < chart.values.size(); ++i) {
    const double hw = i < chart.half_widths.size() ? chart.half_widths[i] : 0.0;
    if (std::isfinite(chart.values[i] + hw)) y_max = std::max(y_max, chart.values[i] + hw);
  }
  const Axes axes = DrawFrame(image, chart.title, chart.y_label, 0.0, y_max * 1.15);
  const int n = static_cast<int>(chart.values.size());
  const int slot = n > 0 ? (kChartW - kLeft - kRight) / n : 1;
  for (int i = 0; i < n; ++i) {
    const double v = chart.values[static_cast<std::size_t>(i)];
    if (!std::isfinite(v)) continue;
    const int x0 = kLeft + i * slot + slot / 4, x1 = kLeft + (i + 1) * slot - slot / 4;
    cv::rectangle(image, cv::Point(x0, axes.Y(v)), cv::Point(x1, axes.Y(0.0)), kSeriesColours[i % kColourCount],
                  cv::FILLED);
    const double hw =
        static_cast<std::size_t>(i) < chart.half_widths.size() ? chart.half_widths[static_cast<std::size_t>(i)] : 0.0;
    if (hw > 0.0) {
      const int xc = (x0 + x1) / 2;
      cv::line(image, {xc, axes.Y(v - hw)}, {xc, axes.Y(v + hw)}, cv::Scalar(0, 0, 0), 2);
      cv::line(image, {xc - 8, axes.Y(v - hw)}, {xc + 8, axes.Y(v - hw)}, cv::Scalar(0, 0, 0), 2);
      cv::line(image, {xc - 8, axes.Y(v + hw)}, {xc + 8, axes.Y(v + hw)}, cv::Scalar(0, 0, 0), 2);
    }
    cv::putText(image, cv::format("%.2f", v), cv::Point(x0, axes.Y(v) - 6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const std::string& label = chart.labels[static_cast<std::size_t>(i)];
    cv::putText(image, label, cv::Point(x0, kChartH - kBottom + 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
  }
  Save(path, image);
}

void WriteLineChart(const std::filesystem::path& path, const LineChart& chart) {
  cv::Mat image(kChartH, kChartW, CV_8UC3, cv::Scalar(255, 255, 255));
  double x_max = 1.0, y_min = chart.y_min, y_max = chart.y_max;
  const bool auto_y = !(chart.y_max > chart.y_min);
  if (auto_y) {
    y_min = std::numeric_limits<double>::infinity();
    y_max = -y_min;
  }
  for (const auto& s : chart.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      x_max = std::max(x_max, s.x[i]);
      if (auto_y && std::isfinite(s.y[i])) {
        y_min = std::min(y_min, s.y[i]);
        y_max = std::max(y_max, s.y[i]);
      }
    }
  }
  if (!std::isfinite(y_min)) y_min = 0.0, y_max = 1.0;
  const Axes axes = DrawFrame(image, chart.title, chart.y_label, y_min, y_max);
  const auto X = [&](double x) {
    return kLeft +
           static_cast<int>(std::lround((x - 1.0) / std::max(x_max - 1.0, 1.0) * (kChartW - kLeft - kRight - 10)));
  };
  for (int k = 1; k <= static_cast<int>(x_max); ++k) {
    cv::putText(image, std::to_string(k), cv::Point(X(k) - 4, kChartH - kBottom + 16), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(image, chart.x_label, cv::Point(kChartW - kRight - 70, kChartH - kBottom + 30), cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t si = 0; si < chart.series.size(); ++si) {
    const auto& s = chart.series[si];
    const cv::Scalar colour = kSeriesColours[si % kColourCount];
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const cv::Point p(X(s.x[i]), axes.Y(s.y[i]));
      cv::circle(image, p, 3, colour, cv::FILLED, cv::LINE_AA);
      if (i > 0) cv::line(image, cv::Point(X(s.x[i - 1]), axes.Y(s.y[i - 1])), p, colour, 2, cv::LINE_AA);
    }
    const int ly = kChartH - 20 + 14 * static_cast<int>(si % 2);
    const int lx = kLeft + static_cast<int>(si / 2) * 190;
    cv::line(image, {lx, ly - 4}, {lx + 20, ly - 4}, colour, 2);
    cv::putText(image, s.name, cv::Point(lx + 26, ly), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  Save(path, image);
}

}  // namespace nextview::evaluator
