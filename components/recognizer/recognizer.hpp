#pragma once
/// @file
/// The recognizer's core (paper IV.B / V.B), no DDS: SIFT on a rectified stereo
/// pair, matching through a FLANN index (built once, cached on disk by the database's
/// content hash) against a feature model learnt from rendered views of every database class
/// (also cached; see README), stereo triangulation, a seeded guided RANSAC rigid fit per
/// class (several instances per class), look-alike families resolved by colour, and the
/// measurement model's covariance on every detection.
///
/// This header speaks Eigen and sim::Image. Recognize's stages, each callable alone, are in
/// view_model.hpp, stereo_matching.hpp, feature_database.hpp, pose_fitting.hpp and
/// detections.hpp (those use OpenCV types: link nextview_sim_opencv to call them).

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "common/estimation/hypothesis.hpp"
#include "common/perception/measurement_model.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/image.hpp"
#include "components/recognizer/recognizer_config.hpp"

namespace nextview::recognizer {

struct FeatureDatabase;

/// One recognised object.
struct RecognizedObject {
  /// Joint class/pose likelihood, world frame: one component per plausible class (look-alike
  /// family members share the pose). Symmetric classes get one component; the estimation
  /// core's symmetry-aware alignment (AlignToWorkingPoint) handles their equivalent poses.
  estimation::Detection detection;
  std::uint32_t matched_features{0};   ///< RANSAC inliers
  std::uint32_t expected_features{0};  ///< model features visible from this view (top class)
  estimation::ClassId top_class{0};
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};  ///< of the top class
};

/// Where the time of one Recognize() call went (milliseconds).
struct RecognizeTiming {
  double features_ms{0};  ///< SIFT on both images
  double stereo_ms{0};    ///< left-right matching and triangulation
  double matching_ms{0};  ///< FLANN against the database + ratio test, patch depths
  double pose_ms{0};      ///< RANSAC, refinement, classes, covariances
  int left_keypoints{0}, right_keypoints{0}, triangulated{0}, database_matches{0};
  int patch_depths{0};  ///< matched keypoints without a right partner given depth by patch search
};

class Recognizer {
 public:
  /// Loads the feature model and its FLANN index from their caches (ViewModelCachePath,
  /// IndexCachePath), or builds (minutes) and caches them. Keeps a reference to `db`.
  /// @throws sim::DatabaseError when the database has no features.
  Recognizer(const sim::ObjectDatabase& db, perception::MeasurementModel model, RecognizerConfig config = {});
  ~Recognizer();
  Recognizer(const Recognizer&) = delete;
  Recognizer& operator=(const Recognizer&) = delete;

  /// Recognises the objects of one rectified stereo pair. `left_rgb` (same size as the grey
  /// images) gives look-alike families their class probabilities; without it they share the
  /// probability equally. Deterministic for equal inputs. Not thread-safe (one per thread).
  /// @throws estimation::InvalidInput (kInvalidArgument) for images of different or wrong sizes.
  std::vector<RecognizedObject> Recognize(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey,
                                          const sim::ImageU8* left_rgb, const StereoCalibration& calibration,
                                          const Eigen::Isometry3d& X_world_camera, RecognizeTiming* timing = nullptr);

  [[nodiscard]] const perception::MeasurementModel& model() const { return model_; }
  void set_model(const perception::MeasurementModel& model) { model_ = model; }
  [[nodiscard]] const RecognizerConfig& config() const { return config_; }
  /// Whether the FLANN index came from the disk cache.
  [[nodiscard]] bool index_was_cached() const;
  /// The feature model and its index, for calling Recognize's stages alone (feature_database.hpp).
  [[nodiscard]] const FeatureDatabase& database() const;

 private:
  struct Impl;
  const sim::ObjectDatabase& db_;
  perception::MeasurementModel model_;
  RecognizerConfig config_;
  std::unique_ptr<Impl> impl_;
};

/// Where the recognizer caches its feature model and FLANN index for `db` and `config`.
std::filesystem::path ViewModelCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config);
std::filesystem::path IndexCachePath(const sim::ObjectDatabase& db, const RecognizerConfig& config);
/// Builds the feature model and index into their caches unless they are there (minutes the
/// first time for 100 classes): lets a tool do it before it starts a loop with deadlines.
void PrepareCaches(const sim::ObjectDatabase& db, const RecognizerConfig& config);

/// Grey image (BT.601, as the renderer's and OpenCV's RGB2GRAY) of an RGB image.
sim::ImageU8 ToGrey(const sim::ImageU8& rgb);

/// The measurement model shipped with the source tree (components/recognizer/data/).
std::filesystem::path DefaultModelPath();

}  // namespace nextview::recognizer
