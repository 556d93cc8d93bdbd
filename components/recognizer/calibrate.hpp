#pragma once
/// @file
/// Measurement-model calibration (paper V.B, Fig. 3): render seeded random
/// views of random scenes at known poses, recognise, compare with the ground truth, fit
/// perception::MeasurementModel, write it as YAML and draw the error cloud with its 97%
/// ellipse as a PNG. Also the ground-truth helpers the quality-bar test shares.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/perception/measurement_model.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"
#include "components/recognizer/recognizer.hpp"

namespace nextview::recognizer {

/// How random evaluation views are drawn: a random scene, a camera on a random azimuth
/// around the table looking at a jittered point near its centre.
struct RandomViewConfig {
  int min_objects{3};
  int max_objects{8};
  double min_radius_m{0.5};  ///< horizontal distance of the camera from the table centre
  double max_radius_m{0.9};
  double min_height_m{0.4};  ///< above the table top
  double max_height_m{0.7};
  double target_jitter_m{0.08};
};

struct RandomView {
  sim::Scene scene;
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
};

/// The view number `index` of the seeded sequence `seed`. Deterministic.
RandomView MakeRandomView(const sim::ObjectDatabase& db, const RandomViewConfig& config, std::uint64_t seed,
                          std::uint64_t index);

/// What the camera really sees of one object (from the rendered depth and instance ids).
struct ObjectVisibility {
  int facing_features{0};    ///< in front of the camera, normal facing it (image bounds ignored)
  int visible_features{0};   ///< of those: in the image, not occluded (rendered id is this object)
  int expected_features{0};  ///< perception::VisibleFeatureIndices, then not occluded
  [[nodiscard]] double visible_fraction() const {
    return facing_features > 0 ? static_cast<double>(visible_features) / facing_features : 0.0;
  }
};
/// @param left the left view rendered with ground truth (instance ids).
ObjectVisibility ComputeVisibility(const sim::ObjectClass& object_class, const Eigen::Isometry3d& X_world_object,
                                   std::uint32_t instance_id, const sim::RenderedView& left,
                                   const RecognizerConfig& config);

/// Index into `objects` of the detection of ground-truth object `scene_objects[truth_index]`
/// (same print group: its class or a look-alike of it, within `max_distance_m`, and no other
/// object of that print group nearer to it), or -1.
int MatchDetection(const sim::ObjectDatabase& db, const std::vector<RecognizedObject>& objects,
                   const std::vector<sim::SceneObject>& scene_objects, std::size_t truth_index,
                   double max_distance_m = 0.05);

/// A detection this far off is a gross error (a wrong pose mode), not measurement noise: the
/// calibration fit leaves it out and the quality test counts it apart from the NEES.
inline constexpr double kGrossTranslationError_m = 0.03;
inline constexpr double kGrossRotationError_rad = 0.26;  // 15 degrees
/// @pre sample.detected. Symmetry-aware (perception::CameraFrameError).
bool IsGrossError(const perception::CalibrationSample& sample);

struct CalibrateOptions {
  std::filesystem::path database_dir;  ///< empty: sim::DefaultDatabaseDir()
  std::uint64_t database_seed{sim::kDefaultDatabaseSeed};
  int views{300};  ///< at least 260 (paper V.B)
  std::uint64_t seed{5};
  std::filesystem::path model_out{"out/calibration/measurement_model.yaml"};
  std::filesystem::path plot_out{"out/calibration/fig3_errors.png"};
  sim::StereoCameraConfig camera;
  sim::RendererConfig renderer;
  RecognizerConfig recognizer;
  RandomViewConfig random_view;
  /// Views rendered and recognised at once (each worker has its own renderer and recognizer,
  /// and loads the feature index); the samples do not depend on it.
  int workers{1};
  /// Called after each view (views done, views) for progress output, from one thread at a
  /// time; may be empty.
  std::function<void(int, int)> progress;
};

struct CalibrationReport {
  int views{0};
  int samples{0};       ///< ground-truth objects with at least one expected visible feature
  int detections{0};    ///< of those, detected
  int gross_errors{0};  ///< detections left out of the fit (IsGrossError)
  perception::MeasurementModel model;
  std::filesystem::path model_path, plot_path;
  double seconds{0};
  /// Empirical 97% ellipse of the translation error in the camera x-z plane (mm): semi-axes.
  double ellipse_major_mm{0}, ellipse_minor_mm{0};
  std::vector<perception::CalibrationSample> samples_used;
};

/// @throws std::invalid_argument for views < 260; perception::ModelError when too few
/// detections; sim::RendererError without EGL.
CalibrationReport Calibrate(const CalibrateOptions& options);

/// The samples of views first_view .. first_view + views - 1 (Calibrate's first step), in view
/// order, on options.workers threads. @throws std::invalid_argument for workers < 1;
/// sim::RendererError without EGL.
std::vector<perception::CalibrationSample> CollectCalibrationSamples(const sim::ObjectDatabase& db,
                                                                     const CalibrateOptions& options, int first_view,
                                                                     int views);

/// Draws the translation errors (camera x right, z forward; mm) of the detected samples with
/// their 97% ellipse (and the fitted model's at the median distance and features) as a PNG.
/// @return the empirical ellipse's semi-axes (major, minor) in mm.
std::pair<double, double> DrawErrorPlot(const std::vector<perception::CalibrationSample>& samples,
                                        const perception::MeasurementModel& model, const std::filesystem::path& png);

}  // namespace nextview::recognizer
