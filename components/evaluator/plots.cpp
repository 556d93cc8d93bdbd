#include "components/evaluator/plots.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace nextview::evaluator {
namespace {

constexpr double kPxPerM = 900.0;       // 0.9 px per mm
constexpr double kHalfWidthM = 0.45;    // world x range of each panel
constexpr double kHalfHeightM = 0.35;   // world y (top) range; side view: z in [-0.05, 0.65 * ...]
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

void DrawEllipse(cv::Mat& image, const Eigen::Vector2d& mean_px, const Eigen::Matrix2d& cov_px, const cv::Scalar& colour,
                 double alpha) {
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
      cv::circle(image, ToPixel(p, false, x0), current ? 7 : 4, current ? cv::Scalar(0, 0, 220) : cv::Scalar(90, 90, 90),
                 current ? cv::FILLED : 1, cv::LINE_AA);
      cv::putText(image, std::to_string(vp.id), ToPixel(p, false, x0) + cv::Point2d(8, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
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

}  // namespace nextview::evaluator
