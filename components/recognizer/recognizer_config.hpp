#pragma once
/// @file
/// The recognizer's settings: the stereo pair's calibration and the tuning of every stage
/// (recognizer.hpp and the stage headers share them).

#include <cstdint>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"

namespace nextview::recognizer {

/// Calibration of a rectified stereo pair: both cameras share `intrinsics`; the right one
/// sits `baseline_m` along the left one's x axis (disparity d = fx * baseline_m / Z).
struct StereoCalibration {
  sim::CameraIntrinsics intrinsics;
  double baseline_m{0.12};
};

/// Tuning of the recognition pipeline. Defaults are the ones the quality-bar test measured.
struct RecognizerConfig {
  double match_ratio{1.0};              ///< Lowe ratio against the nearest other print group (1: off)
  double max_descriptor_distance{330};  ///< database neighbours further away (L2) are ignored
  double stereo_ratio{0.8};             ///< ratio test of left-right descriptor matches
  double stereo_row_tolerance_px{1.5};  ///< rectified pair: same row within this
  double min_disparity_px{2.0};
  double max_disparity_px{320.0};
  /// A database-matched left keypoint without a right partner gets its depth from a patch
  /// search along its row in the right image (normalised cross-correlation): 0 turns it off.
  int patch_half_size_px{5};
  double patch_min_ncc{0.9};         ///< the best correlation must reach this
  double patch_unique_margin{0.05};  ///< and beat the best one 2 px away or more by this
  int flann_trees{4};
  int flann_checks{128};
  int knn{20};  ///< database neighbours per query (look-alike copies)
  int ransac_iterations{1000};
  int ransac_stall_iterations{200};  ///< stop after this many samples without a better fit
  std::uint64_t ransac_seed{1};
  double inlier_px{2.5};            ///< reprojection tolerance in u and v
  double inlier_disparity_px{1.5};  ///< tolerance in disparity
  int min_inliers{6};
  int max_instances_per_class{4};
  double overlap_shrink_m{0.01};  ///< fits whose shapes overlap by more are one object
  /// Objects rest on a face: a fit whose nearest object axis is within this of the world's
  /// vertical is refitted with that axis vertical (position and yaw free); 0 turns it off.
  double resting_max_tilt_rad{0.8};
  /// The resting refit replaces the free fit when it keeps at least this share of its inliers.
  double resting_min_inlier_share{0.6};
  double colour_sigma{0.03};           ///< chromaticity noise of one feature's colour
  int colour_max_points{6};            ///< effective number of independent colour samples
  double min_class_probability{0.02};  ///< look-alike members below are dropped
  double max_range_m{3.0};
  double max_view_angle_rad{1.3};        ///< features seen more obliquely are not expected visible
  double min_feature_size_px{2.0};       ///< nor those projecting smaller than this
  double sift_contrast_threshold{0.02};  ///< OpenCV SIFT's contrastThreshold (its default: 0.04)
  int training_views{128};               ///< rendered views per class the feature model is learnt from
  bool cache_index{true};                ///< keep the FLANN index in <db dir>/flann-<hash>.bin

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("match_ratio", match_ratio,
      "ratio test against the nearest feature of another print (1: off; RANSAC sorts the matches)",
      Range<double>{0.1, 1.0});
    v("max_descriptor_distance", max_descriptor_distance, "database neighbours further away (SIFT L2) are ignored",
      Range<double>{1.0, 2000.0});
    v("stereo_ratio", stereo_ratio, "ratio test of left-right matches", Range<double>{0.1, 1.0});
    v("stereo_row_tolerance_px", stereo_row_tolerance_px, "rectified rows must agree within this (px)",
      Range<double>{0.1, 10.0});
    v("min_disparity_px", min_disparity_px, "smallest disparity triangulated (px)", Range<double>{0.1, 1000.0});
    v("max_disparity_px", max_disparity_px, "largest disparity triangulated (px)", Range<double>{1.0, 4000.0});
    v("patch_half_size_px", patch_half_size_px,
      "depth of matched keypoints without a right partner by patch correlation: half patch size (px; 0: off)",
      Range<int>{0, 20});
    v("patch_min_ncc", patch_min_ncc, "patch depth: least normalised cross-correlation", Range<double>{0.0, 1.0});
    v("patch_unique_margin", patch_unique_margin,
      "patch depth: the best correlation beats any 2 px or more away by this", Range<double>{0.0, 1.0});
    v("flann_trees", flann_trees, "randomised kd-trees of the FLANN index", Range<int>{1, 32});
    v("flann_checks", flann_checks, "leaves FLANN visits per query", Range<int>{1, 4096});
    v("knn", knn, "database neighbours per query", Range<int>{2, 64});
    v("ransac_iterations", ransac_iterations, "RANSAC samples per class and instance", Range<int>{10, 100000});
    v("ransac_stall_iterations", ransac_stall_iterations, "RANSAC stops after this many samples without progress",
      Range<int>{1, 100000});
    v("ransac_seed", ransac_seed, "seed of RANSAC sampling", Range<std::uint64_t>{0, ~std::uint64_t{0}});
    v("inlier_px", inlier_px, "inlier reprojection tolerance (px)", Range<double>{0.1, 50.0});
    v("inlier_disparity_px", inlier_disparity_px, "inlier disparity tolerance (px)", Range<double>{0.1, 50.0});
    v("min_inliers", min_inliers, "inliers needed for a detection", Range<int>{3, 10000});
    v("max_instances_per_class", max_instances_per_class, "instances of one class searched", Range<int>{1, 64});
    v("overlap_shrink_m", overlap_shrink_m,
      "a weaker fit whose shape, shrunk by this on every side, overlaps a stronger one's is dropped (m)",
      Range<double>{0.0, 0.2});
    v("resting_max_tilt_rad", resting_max_tilt_rad,
      "fits whose nearest object axis is this close to vertical are refitted resting on a face (rad; 0: off)",
      Range<double>{0.0, 1.5708});
    v("resting_min_inlier_share", resting_min_inlier_share,
      "the resting refit is kept when it keeps this share of the free fit's inliers", Range<double>{0.0, 1.0});
    v("colour_sigma", colour_sigma, "chromaticity noise per feature", Range<double>{1e-4, 1.0});
    v("colour_max_points", colour_max_points, "colour samples counted as independent", Range<int>{1, 1000});
    v("min_class_probability", min_class_probability, "look-alike classes below are dropped", Range<double>{0.0, 0.5});
    v("max_range_m", max_range_m, "features further away are not expected visible (m)", Range<double>{0.1, 100.0});
    v("max_view_angle_rad", max_view_angle_rad, "features seen more obliquely are not expected visible",
      Range<double>{0.1, 1.5708});
    v("min_feature_size_px", min_feature_size_px, "features projecting smaller are not expected visible (px)",
      Range<double>{0.0, 100.0});
    v("sift_contrast_threshold", sift_contrast_threshold,
      "SIFT contrast threshold, images and feature model (lower: more, weaker keypoints)", Range<double>{0.001, 0.2});
    v("training_views", training_views, "rendered views per class the feature model is learnt from",
      Range<int>{1, 1000});
    v("cache_index", cache_index, "cache the FLANN index next to the database");
  }
  /// @throws config::ConfigError when min_disparity_px >= max_disparity_px.
  void Validate() const;
};

}  // namespace nextview::recognizer
