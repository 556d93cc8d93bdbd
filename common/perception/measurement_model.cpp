#include "common/perception/measurement_model.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace nextview::perception {
namespace {

double Logistic(double n, double p_max, double n50, double width) {
  return p_max / (1.0 + std::exp(-(n - n50) / width));
}

/// The factor k on S for which the mean NEES of the detections (classes without continuous
/// symmetry, 6 degrees of freedom) under the full model, floors included, is 6. The second-
/// moment fit alone would give 6 only without the floors, which are of the size of the
/// typical error and so make the covariances too cautious (mean NEES ~4 measured).
double ConsistencyScale(std::span<const CalibrationSample> samples, const MeasurementModel& m) {
  std::vector<std::pair<Vector6d, double>> errors;  // (camera-frame error, distance)
  std::vector<double> features;
  for (const auto& s : samples) {
    if (!s.detected || s.symmetry.kind == estimation::Symmetry::Kind::kContinuousZ) continue;
    errors.emplace_back(CameraFrameError(s),
                        (s.X_world_object_true.translation() - s.X_world_camera.translation()).norm());
    features.push_back(s.matched_features);
  }
  if (errors.empty()) return 1.0;
  auto mean_nees = [&](double k) {
    MeasurementModel scaled = m;
    scaled.normalized_covariance *= k;
    double sum = 0.0;
    for (std::size_t i = 0; i < errors.size(); ++i) {
      const Matrix6d c = scaled.CovarianceCamera(std::max(errors[i].second, 1e-3), features[i]);
      sum += errors[i].first.dot(c.ldlt().solve(errors[i].first));
    }
    return sum / static_cast<double>(errors.size());
  };
  // Mean NEES falls monotonically with k: bisection on log k.
  double lo = std::log(1e-3), hi = std::log(1e3);
  if (mean_nees(std::exp(hi)) > 6.0) return std::exp(hi);  // floors alone are not enough
  if (mean_nees(std::exp(lo)) < 6.0) return std::exp(lo);  // floors alone are too cautious
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mean_nees(std::exp(mid)) > 6.0 ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace

MeasurementModel MeasurementModel::Default() {
  MeasurementModel m;
  m.normalized_covariance.setZero();
  m.normalized_covariance.diagonal() << std::pow(0.002, 2), std::pow(0.002, 2), std::pow(0.004, 2), std::pow(0.026, 2),
      std::pow(0.026, 2), std::pow(0.026, 2);
  return m;
}

Eigen::Matrix<double, 6, 1> MeasurementModel::Scales(double distance_m, double matched_features) const {
  const double s = std::pow(reference_features / std::max(matched_features, 1.0), feature_exponent);
  Eigen::Matrix<double, 6, 1> d;
  d << distance_m * s, distance_m * s, distance_m * distance_m * s, s, s, s;
  return d;
}

Matrix6d MeasurementModel::CovarianceCamera(double distance_m, double matched_features) const {
  const auto d = Scales(distance_m, matched_features);
  Matrix6d cov = d.asDiagonal() * normalized_covariance * d.asDiagonal();
  cov.diagonal().head<3>().array() += min_translation_sigma_m * min_translation_sigma_m;
  cov.diagonal().tail<3>().array() += min_rotation_sigma_rad * min_rotation_sigma_rad;
  return 0.5 * (cov + cov.transpose());
}

Matrix6d MeasurementModel::CovarianceWorld(const Eigen::Isometry3d& X_world_camera,
                                           const Eigen::Vector3d& p_world_object_m,
                                           const Eigen::Vector3d& r_world_object, double matched_features) const {
  const double distance_m = std::max((p_world_object_m - X_world_camera.translation()).norm(), 1e-3);
  const Matrix6d cov_camera = CovarianceCamera(distance_m, matched_features);
  // Camera axes -> world axes for both blocks, then the world rotation perturbation into the
  // rotation-vector chart of the mean: exp(d) exp(r) = exp(r + JlInv(r) d).
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = X_world_camera.rotation();
  A.bottomRightCorner<3, 3>() = estimation::LeftJacobianInverse(r_world_object) * X_world_camera.rotation();
  Matrix6d cov = A * cov_camera * A.transpose();
  return 0.5 * (cov + cov.transpose());
}

double MeasurementModel::DetectionProbability(double visible_features) const {
  return Logistic(visible_features, detection_p_max, detection_n50, detection_width);
}

double MeasurementModel::ExpectedMatchedFeatures(double visible_features) const {
  return match_ratio * std::max(visible_features, 0.0);
}

void MeasurementModel::Validate() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0.0)
      throw ModelError(std::string(name) + ": must be positive, is " + std::to_string(v));
  };
  positive(reference_features, "reference_features");
  positive(feature_exponent, "feature_exponent");
  positive(detection_width, "detection_width");
  positive(match_ratio, "match_ratio");
  if (!std::isfinite(detection_p_max) || detection_p_max <= 0.0 || detection_p_max > 1.0) {
    throw ModelError("detection_p_max: must be in (0, 1], is " + std::to_string(detection_p_max));
  }
  if (!std::isfinite(detection_n50)) throw ModelError("detection_n50: not finite");
  if (!(min_translation_sigma_m >= 0.0) || !(min_rotation_sigma_rad >= 0.0) || !(min_matched_features >= 0.0)) {
    throw ModelError("min_translation_sigma_m, min_rotation_sigma_rad, min_matched_features: must be >= 0");
  }
  if (!normalized_covariance.allFinite()) throw ModelError("normalized_covariance: NaN or infinite entry");
  if ((normalized_covariance - normalized_covariance.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * normalized_covariance.cwiseAbs().maxCoeff()) {
    throw ModelError("normalized_covariance: not symmetric");
  }
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(normalized_covariance);
  if (eig.eigenvalues().minCoeff() <= 0.0) throw ModelError("normalized_covariance: not positive definite");
}

MeasurementModel MeasurementModel::Load(const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw ModelError(path.string() + ": " + e.what());
  }
  MeasurementModel m = Default();
  const auto key = [&](const char* name) -> YAML::Node {
    const YAML::Node node = root[name];
    if (!node) throw ModelError(path.string() + ": missing key '" + name + "'");
    return node;
  };
  try {
    if (!root.IsMap()) throw ModelError(path.string() + ": not a YAML map");
    const auto version = key("format_version").as<int>();
    if (version != 1) throw ModelError(path.string() + ": format_version " + std::to_string(version) + " is not 1");
    m.reference_features = key("reference_features").as<double>();
    if (const YAML::Node exponent = root["feature_exponent"]) m.feature_exponent = exponent.as<double>();  // optional
    const YAML::Node cov = key("normalized_covariance");
    if (!cov.IsSequence() || cov.size() != 36) {
      throw ModelError(path.string() + ": normalized_covariance must list 36 numbers (row-major 6x6)");
    }
    for (int i = 0; i < 36; ++i) m.normalized_covariance(i / 6, i % 6) = cov[static_cast<std::size_t>(i)].as<double>();
    m.min_translation_sigma_m = key("min_translation_sigma_m").as<double>();
    m.min_rotation_sigma_rad = key("min_rotation_sigma_rad").as<double>();
    m.min_matched_features = key("min_matched_features").as<double>();
    m.detection_p_max = key("detection_p_max").as<double>();
    m.detection_n50 = key("detection_n50").as<double>();
    m.detection_width = key("detection_width").as<double>();
    m.match_ratio = key("match_ratio").as<double>();
    if (const YAML::Node scale = root["consistency_scale"]) m.consistency_scale = scale.as<double>();  // optional
    m.calibration_views = key("calibration_views").as<int>();
    m.calibration_detections = key("calibration_detections").as<int>();
  } catch (const YAML::Exception& e) {
    throw ModelError(path.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  try {
    m.Validate();
  } catch (const ModelError& e) {
    throw ModelError(path.string() + ": " + e.what());
  }
  return m;
}

void MeasurementModel::Save(const std::filesystem::path& path) const {
  Validate();
  std::ostringstream out;
  out.precision(17);
  out << "# nextview measurement model (common/perception/measurement_model.hpp), written by nextview calibrate\n"
      << "format_version: 1\n"
      << "reference_features: " << reference_features << "\n"
      << "# s = (reference_features / matched)^feature_exponent\n"
      << "feature_exponent: " << feature_exponent << "\n"
      << "# row-major 6x6, camera frame (x, y, z, rx, ry, rz), normalised by diag(d s, d s, d^2 s, s, s, s)\n"
      << "normalized_covariance: [";
  for (int i = 0; i < 36; ++i) out << (i ? ", " : "") << normalized_covariance(i / 6, i % 6);
  out << "]\n"
      << "min_translation_sigma_m: " << min_translation_sigma_m << "\n"
      << "min_rotation_sigma_rad: " << min_rotation_sigma_rad << "\n"
      << "min_matched_features: " << min_matched_features << "\n"
      << "detection_p_max: " << detection_p_max << "\n"
      << "detection_n50: " << detection_n50 << "\n"
      << "detection_width: " << detection_width << "\n"
      << "match_ratio: " << match_ratio << "\n"
      << "# factor already in normalized_covariance: the calibration's mean NEES is 6\n"
      << "consistency_scale: " << consistency_scale << "\n"
      << "calibration_views: " << calibration_views << "\n"
      << "calibration_detections: " << calibration_detections << "\n";
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) throw ModelError(tmp.string() + ": cannot write");
    file << out.str();
    if (!file.flush()) throw ModelError(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ModelError(path.string() + ": cannot rename the temporary file: " + ec.message());
}

Vector6d CameraFrameError(const CalibrationSample& sample) {
  const Eigen::Matrix3d R_camera_world = sample.X_world_camera.rotation().transpose();
  const Eigen::Matrix3d R_true = sample.X_world_object_true.rotation();
  const Eigen::Matrix3d R_measured =
      estimation::NearestSymmetricEquivalent(R_true, sample.X_world_object_measured.rotation(), sample.symmetry);
  Vector6d e;
  e.head<3>() =
      R_camera_world * (sample.X_world_object_measured.translation() - sample.X_world_object_true.translation());
  e.tail<3>() = R_camera_world * estimation::RotationVectorFromRotationMatrix(R_measured * R_true.transpose());
  return e;
}

MeasurementModel FitMeasurementModel(std::span<const CalibrationSample> samples, const MeasurementModel& base) {
  MeasurementModel m = base;
  int n_translation = 0, n_full = 0;
  double matched = 0.0, visible = 0.0;
  for (const auto& s : samples) {
    if (!s.detected) continue;
    ++n_translation;
    n_full += s.symmetry.kind != estimation::Symmetry::Kind::kContinuousZ;
    matched += s.matched_features;
    visible += s.visible_features;
  }
  if (n_translation < 10 || n_full < 10) {
    throw ModelError("calibration: " + std::to_string(n_translation) + " detections (" + std::to_string(n_full) +
                     " of classes without continuous symmetry); at least 10 of each are needed");
  }
  // Second moments of the normalised errors u for a feature exponent; the translation block
  // from every detection, the rest from classes whose rotation is fully observable.
  struct Moments {
    Eigen::Matrix3d translation = Eigen::Matrix3d::Zero();
    Matrix6d full = Matrix6d::Zero();
    double log_likelihood{0.0};
  };
  auto moments = [&](double exponent) {
    MeasurementModel trial = base;
    trial.feature_exponent = exponent;
    Moments mo;
    double sum_log_t = 0.0, sum_log_r = 0.0;  // sum of log s over the samples of each block
    for (const auto& s : samples) {
      if (!s.detected) continue;
      const double distance_m = (s.X_world_object_true.translation() - s.X_world_camera.translation()).norm();
      const auto scales = trial.Scales(distance_m, s.matched_features);
      const Vector6d u = CameraFrameError(s).cwiseQuotient(scales);
      mo.translation += u.head<3>() * u.head<3>().transpose();
      sum_log_t += std::log(scales(3));
      if (s.symmetry.kind != estimation::Symmetry::Kind::kContinuousZ) {
        mo.full += u * u.transpose();
        sum_log_r += std::log(scales(3));
      }
    }
    mo.translation /= n_translation;
    mo.full /= n_full;
    // Gaussian log-likelihood at the ML covariance (constants dropped): the translation
    // errors of all detections and the rotation errors of the fully observable ones.
    mo.log_likelihood = -0.5 * n_translation * std::log(mo.translation.determinant()) - 3.0 * sum_log_t -
                        0.5 * n_full * std::log(mo.full.bottomRightCorner<3, 3>().determinant()) - 3.0 * sum_log_r;
    return mo;
  };
  // How fast the error shrinks with the matched features: sqrt (0.5) for independent
  // features; fitted, since few-inlier fits are worse than that (their error has a tail).
  double best_ll = -std::numeric_limits<double>::infinity();
  for (double exponent = 0.2; exponent <= 1.5001; exponent += 0.05) {
    const double ll = moments(exponent).log_likelihood;
    if (std::isfinite(ll) && ll > best_ll) best_ll = ll, m.feature_exponent = exponent;
  }
  const Moments fitted = moments(m.feature_exponent);
  m.normalized_covariance = fitted.full;
  m.normalized_covariance.topLeftCorner<3, 3>() = fitted.translation;
  m.normalized_covariance = 0.5 * (m.normalized_covariance + m.normalized_covariance.transpose()).eval();
  // A rotation block fitted without one cross term can lose definiteness; nudge it back.
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(m.normalized_covariance);
  if (eig.eigenvalues().minCoeff() <= 0.0) {
    Eigen::Matrix<double, 6, 1> values = eig.eigenvalues().cwiseMax(1e-12);
    m.normalized_covariance = eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  }
  m.match_ratio = visible > 0.0 ? std::max(matched / visible, 1e-3) : base.match_ratio;
  m.consistency_scale = ConsistencyScale(samples, m);
  m.normalized_covariance *= m.consistency_scale;

  // Detection curve: grid search of the Bernoulli log-likelihood, over samples binned by
  // their (integer) visible-feature count so that the search does not scale with the views.
  std::map<long, std::pair<int, int>> bins;  // visible -> (detected, missed)
  for (const auto& s : samples) {
    auto& bin = bins[std::lround(s.visible_features)];
    (s.detected ? bin.first : bin.second) += 1;
  }
  double best = -std::numeric_limits<double>::infinity();
  for (double p_max = 0.5; p_max <= 0.9951; p_max += 0.01) {
    for (double n50 = 0.0; n50 <= 300.0; n50 += 1.0) {
      for (double width = 0.5; width <= 60.0; width *= 1.25) {
        double ll = 0.0;
        for (const auto& [visible_count, counts] : bins) {
          const double p =
              std::clamp(Logistic(static_cast<double>(visible_count), p_max, n50, width), 1e-9, 1.0 - 1e-9);
          ll += counts.first * std::log(p) + counts.second * std::log1p(-p);
        }
        if (ll > best) {
          best = ll;
          m.detection_p_max = p_max;
          m.detection_n50 = n50;
          m.detection_width = width;
        }
      }
    }
  }
  m.calibration_views = static_cast<int>(samples.size());
  m.calibration_detections = n_translation;
  m.Validate();
  return m;
}

}  // namespace nextview::perception
