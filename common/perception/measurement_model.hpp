#pragma once
/// @file
/// The recognizer's measurement model (paper V.B, Fig. 3): how uncertain a detection's pose
/// is and how likely an object is detected at all, as functions of the viewing distance and
/// the number of features. Fitted by `nextview calibrate` from rendered views at known poses
/// (FitMeasurementModel), read by the recognizer (covariances of its detections) and by the
/// planner (predicted observations).
///
/// Error model, in the left camera's optical frame (x right, y down, z forward): with
/// d the camera-object distance (m), n the matched features and s = (n_ref / n)^beta,
///   e = D * u,  D = diag(d s, d s, d^2 s, s, s, s),  u ~ N(0, S)
/// where e = (translation error (m), rotation error (rad) as the rotation vector of
/// R_measured R_true^T, both in camera axes) and S is a full 6x6 covariance: lateral error
/// grows with d, stereo depth error with d^2 (disparity ~ 1/d), and both shrink with the
/// features: beta = 0.5 (a least-squares fit over n independent points) by default, fitted
/// by calibration (few-inlier fits are worse than that). S captures the
/// correlations (the tilted ellipsoid of Fig. 3). Floors (variances added in quadrature)
/// keep very many features from claiming sub-pixel certainty.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>

#include "common/estimation/pose.hpp"

namespace nextview::perception {

using estimation::Matrix6d;
using estimation::Vector6d;

/// A model file that cannot be read or holds bad values; names the file and the key.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MeasurementModel {
  /// n_ref of the file comment: S is the normalised error covariance at this many features.
  double reference_features{30.0};
  /// beta of the file comment.
  double feature_exponent{0.5};
  /// Normalised error covariance S (see the file comment); units m^2 / m^2 (x, y), m^2 / m^4 (z),
  /// rad^2 (rotation).
  Matrix6d normalized_covariance{Matrix6d::Zero()};
  double min_translation_sigma_m{0.001};
  double min_rotation_sigma_rad{0.004};
  /// Fewer matched features than this never make a detection (the recognizer's gate).
  double min_matched_features{8.0};
  /// Detection probability p(n_visible) = p_max / (1 + exp(-(n_visible - n50) / width)).
  double detection_p_max{0.98};
  double detection_n50{25.0};
  double detection_width{8.0};
  /// Matched features per visible model feature (when detected).
  double match_ratio{0.3};
  /// Factor already applied to S so that the calibration detections' mean NEES (6 DOF,
  /// floors included) is 6 (1: not calibrated). Written for the record.
  double consistency_scale{1.0};
  /// Views the model was fitted from (0: the built-in default).
  int calibration_views{0};
  /// Detections behind the fit.
  int calibration_detections{0};

  /// Sane values before any calibration: 2 mm lateral and 4 mm depth at 1 m with 30
  /// features, 1.5 degrees rotation.
  static MeasurementModel Default();

  /// Error covariance in the camera frame (e of the file comment) for an object at
  /// `distance_m` with `matched_features` features. @pre distance_m > 0.
  [[nodiscard]] Matrix6d CovarianceCamera(double distance_m, double matched_features) const;
  /// The diagonal of D (file comment).
  [[nodiscard]] Eigen::Matrix<double, 6, 1> Scales(double distance_m, double matched_features) const;
  /// The covariance of the 6D pose vector (x, y, z, r) in the world frame, its rotation part
  /// in the rotation-vector chart at r_world_object (inverse left Jacobian): ready for a
  /// PoseGaussian whose mean is (p_world_object_m, r_world_object).
  [[nodiscard]] Matrix6d CovarianceWorld(const Eigen::Isometry3d& X_world_camera,
                                         const Eigen::Vector3d& p_world_object_m, const Eigen::Vector3d& r_world_object,
                                         double matched_features) const;
  [[nodiscard]] double DetectionProbability(double visible_features) const;
  [[nodiscard]] double ExpectedMatchedFeatures(double visible_features) const;

  /// @throws ModelError naming the value that is wrong.
  void Validate() const;
  /// YAML. @throws ModelError naming the file (and key).
  static MeasurementModel Load(const std::filesystem::path& path);
  /// Written atomically (temporary file + rename). @throws ModelError.
  void Save(const std::filesystem::path& path) const;
};

/// One calibration view of one object: where it was and what the recognizer made of it.
struct CalibrationSample {
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  Eigen::Isometry3d X_world_object_true{Eigen::Isometry3d::Identity()};
  bool detected{false};
  /// Valid when detected.
  Eigen::Isometry3d X_world_object_measured{Eigen::Isometry3d::Identity()};
  double matched_features{0.0};
  double visible_features{0.0};
  estimation::Symmetry symmetry;
};

/// The error vector e of the file comment (camera frame), symmetry-aware: the measured
/// orientation is first replaced by its symmetric equivalent closest to the truth.
/// @pre sample.detected.
Vector6d CameraFrameError(const CalibrationSample& sample);

/// Maximum-likelihood fit: S = mean of u u^T over the detections (rotation block from the
/// classes without continuous symmetry, whose rotation about z is not observable), then
/// scaled by `consistency_scale` so that the detections' mean NEES under the model with its
/// floors is the 6 of an honest covariance; the
/// detection curve by maximum likelihood over every sample (grid search); match_ratio as
/// matched / visible over the detections. Floors and min_matched_features are kept from
/// `base`. @throws ModelError with fewer than 10 detections.
MeasurementModel FitMeasurementModel(std::span<const CalibrationSample> samples,
                                     const MeasurementModel& base = MeasurementModel::Default());

}  // namespace nextview::perception
