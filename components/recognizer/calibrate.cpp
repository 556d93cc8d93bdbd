#include "components/recognizer/calibrate.hpp"

#include <Eigen/Eigenvalues>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "common/perception/visibility.hpp"
#include "common/sim/rng.hpp"

namespace nextview::recognizer {
namespace {

const std::string& PrintGroup(const sim::ObjectClass& c) { return c.family.empty() ? c.name : c.family; }

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// -2 ln(1 - 0.97): the chi-square (2 dof) radius of the 97% ellipse.
constexpr double kChi2_97_2d = 7.0131;

}  // namespace

bool IsGrossError(const perception::CalibrationSample& sample) {
  const auto e = perception::CameraFrameError(sample);
  return e.head<3>().norm() > kGrossTranslationError_m || e.tail<3>().norm() > kGrossRotationError_rad;
}

RandomView MakeRandomView(const sim::ObjectDatabase& db, const RandomViewConfig& config, std::uint64_t seed,
                          std::uint64_t index) {
  sim::Rng rng(sim::DeriveSeed(seed, "view:" + std::to_string(index)));
  sim::SceneGeneratorConfig scene_config;
  scene_config.object_count = rng.Int(config.min_objects, config.max_objects);
  RandomView view;
  view.scene = sim::GenerateScene(db, scene_config, sim::DeriveSeed(seed, "scene:" + std::to_string(index)));
  const double azimuth = rng.Uniform(0.0, 2.0 * estimation::kPi);
  const double radius = rng.Uniform(config.min_radius_m, config.max_radius_m);
  const double height = rng.Uniform(config.min_height_m, config.max_height_m);
  const Eigen::Vector3d eye(radius * std::cos(azimuth), radius * std::sin(azimuth), height);
  const Eigen::Vector3d target(rng.Uniform(-config.target_jitter_m, config.target_jitter_m),
                               rng.Uniform(-config.target_jitter_m, config.target_jitter_m), 0.05);
  view.X_world_camera = sim::LookAt(eye, target);
  return view;
}

ObjectVisibility ComputeVisibility(const sim::ObjectClass& object_class, const Eigen::Isometry3d& X_world_object,
                                   std::uint32_t instance_id, const sim::RenderedView& left,
                                   const RecognizerConfig& config) {
  ObjectVisibility out;
  const Eigen::Isometry3d X_camera_object = left.X_world_camera.inverse() * X_world_object;
  const auto& K = left.intrinsics;
  auto seen = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d uv = K.Project(p);
    const int x = static_cast<int>(std::lround(uv.x())), y = static_cast<int>(std::lround(uv.y()));
    if (x < 0 || y < 0 || x >= K.width || y >= K.height) return false;
    return left.instance_id.at(x, y) == instance_id;
  };
  const double cos_max = std::cos(config.max_view_angle_rad);
  for (const auto& f : object_class.features) {
    const Eigen::Vector3d p = X_camera_object * f.p_object_m.cast<double>();
    if (p.z() <= 0.01) continue;
    const Eigen::Vector3d n = X_camera_object.linear() * f.n_object.cast<double>();
    if (n.dot(-p.normalized()) < cos_max) continue;
    ++out.facing_features;
    if (seen(p)) ++out.visible_features;
  }
  const perception::ViewGeometry view = perception::MakeViewGeometry(K, left.X_world_camera, config);
  for (std::uint32_t i : perception::VisibleFeatureIndices(object_class, X_world_object, view))
    if (seen(X_camera_object * object_class.features[i].p_object_m.cast<double>())) ++out.expected_features;
  return out;
}

int MatchDetection(const sim::ObjectDatabase& db, const std::vector<RecognizedObject>& objects,
                   const std::vector<sim::SceneObject>& scene_objects, std::size_t truth_index, double max_distance_m) {
  const auto& truth = scene_objects.at(truth_index);
  const auto* truth_class = db.Find(truth.class_id);
  if (!truth_class) return -1;
  int best = -1;
  double best_distance = max_distance_m;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto* c = db.Find(objects[i].top_class);
    if (!c || PrintGroup(*c) != PrintGroup(*truth_class)) continue;
    const Eigen::Vector3d p = objects[i].X_world_object.translation();
    const double d = (p - truth.X_world_object.translation()).norm();
    if (d >= best_distance) continue;
    // One object per detection: another object of the print group nearer to it claims it
    // (the green soup box lies on the blue one, 4 cm apart).
    bool nearer_other = false;
    for (std::size_t j = 0; j < scene_objects.size() && !nearer_other; ++j) {
      const auto* other = db.Find(scene_objects[j].class_id);
      nearer_other = j != truth_index && other && PrintGroup(*other) == PrintGroup(*truth_class) &&
                     (p - scene_objects[j].X_world_object.translation()).norm() < d;
    }
    if (nearer_other) continue;
    best_distance = d;
    best = static_cast<int>(i);
  }
  return best;
}

std::pair<double, double> DrawErrorPlot(const std::vector<perception::CalibrationSample>& samples,
                                        const perception::MeasurementModel& model, const std::filesystem::path& png) {
  std::vector<Eigen::Vector2d> errors_mm;
  std::vector<double> distances, matched;
  for (const auto& s : samples) {
    if (!s.detected) continue;
    const auto e = perception::CameraFrameError(s);
    errors_mm.emplace_back(1000.0 * e(0), 1000.0 * e(2));
    distances.push_back((s.X_world_object_true.translation() - s.X_world_camera.translation()).norm());
    matched.push_back(s.matched_features);
  }
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& e : errors_mm) cov += e * e.transpose();
  if (!errors_mm.empty()) cov /= static_cast<double>(errors_mm.size());
  Eigen::Matrix2d model_cov = Eigen::Matrix2d::Identity();
  if (!distances.empty()) {
    const auto c = model.CovarianceCamera(Median(distances), Median(matched));
    model_cov << c(0, 0), c(0, 2), c(2, 0), c(2, 2);
    model_cov *= 1e6;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double major = std::sqrt(kChi2_97_2d * std::max(0.0, eig.eigenvalues()(1)));
  const double minor = std::sqrt(kChi2_97_2d * std::max(0.0, eig.eigenvalues()(0)));

  const int size = 800, margin = 60;
  cv::Mat image(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  double extent = 1.3 * std::max(major, 1.0);
  for (const auto& e : errors_mm) extent = std::max(extent, 1.05 * std::max(std::abs(e.x()), std::abs(e.y())));
  extent = std::min(extent, 4.0 * std::max(major, 1.0));
  const double scale = (size / 2.0 - margin) / extent;
  const cv::Point2d centre(size / 2.0, size / 2.0);
  auto to_px = [&](const Eigen::Vector2d& e) {
    return cv::Point(cv::saturate_cast<int>(centre.x + scale * e.x()),
                     cv::saturate_cast<int>(centre.y - scale * e.y()));
  };
  // grid every 1, 2, 5, 10 ... mm
  double step = 1.0;
  while (extent / step > 8) step *= (std::fmod(std::log10(step), 1.0) == 0.0 ? 2.0 : 2.5);
  for (double g = -std::floor(extent / step) * step; g <= extent; g += step) {
    const cv::Scalar grey = std::abs(g) < 1e-9 ? cv::Scalar(0, 0, 0) : cv::Scalar(220, 220, 220);
    cv::line(image, to_px({g, -extent}), to_px({g, extent}), grey, 1);
    cv::line(image, to_px({-extent, g}), to_px({extent, g}), grey, 1);
    char label[32];
    std::snprintf(label, sizeof label, "%g", g);
    cv::putText(image, label, to_px({g, -extent}) + cv::Point(-10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1);
    cv::putText(image, label, to_px({-extent, g}) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1);
  }
  for (const auto& e : errors_mm) cv::circle(image, to_px(e), 2, cv::Scalar(40, 40, 40), cv::FILLED, cv::LINE_AA);
  auto draw_ellipse = [&](const Eigen::Matrix2d& c, const cv::Scalar& colour) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> s(c);
    const Eigen::Vector2d axis = s.eigenvectors().col(1);
    const double a = std::sqrt(kChi2_97_2d * std::max(0.0, s.eigenvalues()(1))) * scale;
    const double b = std::sqrt(kChi2_97_2d * std::max(0.0, s.eigenvalues()(0))) * scale;
    const double angle_deg = -std::atan2(axis.y(), axis.x()) * 180.0 / estimation::kPi;
    cv::ellipse(image, centre, cv::Size2d(a, b), angle_deg, 0, 360, colour, 2, cv::LINE_AA);
  };
  draw_ellipse(cov, cv::Scalar(220, 30, 30));        // empirical: red (RGB image)
  draw_ellipse(model_cov, cv::Scalar(30, 30, 220));  // model at the median distance/features: blue
  char title[200];
  std::snprintf(title, sizeof title, "translation error, camera x (right) vs z (depth), mm; %zu detections",
                errors_mm.size());
  cv::putText(image, title, {margin, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(image, "red: 97% ellipse of the errors; blue: fitted model at median distance and features",
              {margin, size - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  sim::ImageU8 out(size, size, 3);
  std::memcpy(out.data.data(), image.data, out.data.size());
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  sim::WritePng(png, out);
  return {major, minor};
}

std::vector<perception::CalibrationSample> CollectCalibrationSamples(const sim::ObjectDatabase& db,
                                                                     const CalibrateOptions& options, int first_view,
                                                                     int views) {
  if (options.workers < 1) throw std::invalid_argument("calibrate: workers must be at least 1");
  const StereoCalibration calibration{options.camera.Intrinsics(), options.camera.baseline_m};
  // Each view's samples go to its own slot and are joined in view order: the same samples
  // for any number of workers (each owns a renderer and a recognizer: neither is thread-safe).
  std::vector<std::vector<perception::CalibrationSample>> per_view(static_cast<std::size_t>(std::max(views, 0)));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards done, failure and the progress callback
  int done = 0;
  std::exception_ptr failure;
  const auto work = [&] {
    try {
      sim::Renderer renderer(db, options.renderer);
      Recognizer recognizer(db, perception::MeasurementModel::Default(), options.recognizer);
      for (int k = next++; k < views && !failed; k = next++) {
        const int v = first_view + k;
        const RandomView view = MakeRandomView(db, options.random_view, options.seed, static_cast<std::uint64_t>(v));
        const sim::StereoFrame frame =
            renderer.RenderStereo(view.scene, view.X_world_camera, options.camera,
                                  sim::DeriveSeed(options.seed, "noise:" + std::to_string(v)));
        const auto objects = recognizer.Recognize(ToGrey(frame.left.rgb), ToGrey(frame.right.rgb), &frame.left.rgb,
                                                  calibration, view.X_world_camera);
        auto& samples = per_view[static_cast<std::size_t>(k)];
        for (std::size_t i = 0; i < view.scene.objects.size(); ++i) {
          const auto& truth = view.scene.objects[i];
          const auto& cls = *db.Find(truth.class_id);
          const auto visibility = ComputeVisibility(cls, truth.X_world_object, static_cast<std::uint32_t>(i + 1),
                                                    frame.left, options.recognizer);
          if (visibility.expected_features == 0) continue;
          perception::CalibrationSample sample;
          sample.X_world_camera = view.X_world_camera;
          sample.X_world_object_true = truth.X_world_object;
          sample.visible_features = visibility.expected_features;
          sample.symmetry = cls.shape.symmetry;
          const int match = MatchDetection(db, objects, view.scene.objects, i);
          if (match >= 0) {
            sample.detected = true;
            sample.X_world_object_measured = objects[static_cast<std::size_t>(match)].X_world_object;
            sample.matched_features = objects[static_cast<std::size_t>(match)].matched_features;
          }
          samples.push_back(sample);
        }
        const std::lock_guard lock(mutex);
        ++done;
        if (options.progress) options.progress(done, views);
      }
    } catch (...) {
      const std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < std::min(options.workers, std::max(views, 1)); ++w) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  std::vector<perception::CalibrationSample> all;
  for (auto& samples : per_view) all.insert(all.end(), samples.begin(), samples.end());
  return all;
}

CalibrationReport Calibrate(const CalibrateOptions& options) {
  if (options.views < 260) throw std::invalid_argument("calibrate: views must be at least 260 (paper V.B)");
  const auto start = std::chrono::steady_clock::now();
  const auto dir = options.database_dir.empty() ? sim::DefaultDatabaseDir() : options.database_dir;
  const sim::ObjectDatabase db = sim::BuildDatabase(options.database_seed, dir);

  CalibrationReport report;
  report.samples_used = CollectCalibrationSamples(db, options, 0, options.views);
  for (const auto& sample : report.samples_used) report.detections += sample.detected;
  report.views = options.views;
  report.samples = static_cast<int>(report.samples_used.size());
  perception::MeasurementModel base = perception::MeasurementModel::Default();
  base.min_matched_features = options.recognizer.min_inliers;  // the recognizer's own gate
  // Gross errors (a wrong pose mode, not noise about the right one) would dominate a
  // second-moment fit; they are counted and left out of it.
  std::vector<perception::CalibrationSample> fit_samples;
  for (const auto& sample : report.samples_used) {
    if (sample.detected && IsGrossError(sample)) {
      ++report.gross_errors;
      continue;
    }
    fit_samples.push_back(sample);
  }
  report.model = perception::FitMeasurementModel(fit_samples, base);
  report.model.calibration_views = options.views;
  report.model.calibration_detections = report.detections;
  report.model_path = options.model_out;
  if (options.model_out.has_parent_path()) std::filesystem::create_directories(options.model_out.parent_path());
  report.model.Save(options.model_out);
  report.plot_path = options.plot_out;
  std::tie(report.ellipse_major_mm, report.ellipse_minor_mm) =
      DrawErrorPlot(report.samples_used, report.model, options.plot_out);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace nextview::recognizer
