#pragma once
/// @file
/// The recognizer's first stages: SIFT features of both images of a rectified pair, left-right
/// matching along the rows, triangulation, and depth by patch correlation for keypoints
/// without a right partner. Stages of Recognizer (use OpenCV); each can be called alone.

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/sim/camera.hpp"
#include "common/sim/image.hpp"
#include "components/recognizer/recognizer_config.hpp"

namespace nextview::recognizer {

/// SIFT keypoints of one image and their descriptors (one float row each, in keypoint order).
struct ImageFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

/// The SIFT detector of the images and of the feature model: every keypoint, OpenCV's three
/// layers per octave, `config.sift_contrast_threshold`.
cv::Ptr<cv::SIFT> MakeSift(const RecognizerConfig& config);
/// SIFT on the whole of a grey image.
ImageFeatures DetectFeatures(cv::SIFT& sift, const sim::ImageU8& grey);

/// The left camera of a rectified pair and the scale of its disparities (d = fb / Z).
struct RectifiedStereo {
  sim::CameraIntrinsics intrinsics;
  double fx_baseline_px_m{0};  ///< fx * baseline

  /// The camera-frame point (m) of the left pixel (u, v) at disparity d (px). @pre d > 0.
  [[nodiscard]] Eigen::Vector3d PointAt(double u, double v, double d) const;
};
RectifiedStereo MakeRectifiedStereo(const StereoCalibration& calibration);

/// One left keypoint that found its right partner: pixel, disparity, 3D point (left optical).
struct StereoPoint {
  double u{0}, v{0}, d{0};
  bool has_depth{true};  ///< false: a left keypoint without a right partner (image position only)
  Eigen::Vector3d p_camera_m{Eigen::Vector3d::Zero()};
  int left_index{0};
};

/// Per left keypoint the nearest right descriptor on the same rectified row (within
/// stereo_row_tolerance_px) and the disparity limits, ratio-tested (stereo_ratio): the
/// triangulated points, in left keypoint order.
std::vector<StereoPoint> MatchStereo(const ImageFeatures& left, const ImageFeatures& right,
                                     const RectifiedStereo& stereo, const RecognizerConfig& config);

/// Appends the left keypoints that have no point in `points` yet, by image position only
/// (has_depth false): they count as inliers by position, and may get a depth by patch search.
void AppendUnpairedKeypoints(const std::vector<cv::KeyPoint>& left_keypoints, std::vector<StereoPoint>& points);

/// Disparity (px, sub-pixel) of the left pixel (u, v) by normalised cross-correlation of its
/// (2 half + 1)^2 patch along the same row of the right image, or nothing when the best
/// correlation is below `min_ncc`, not `margin` above every one 2 px or more from it (a
/// repeated texture), at the search range's end, or the patch is flat.
std::optional<double> PatchDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v, double min_d,
                                     double max_d, int half, double min_ncc, double margin);

/// Gives the points that `needs_depth` marks (one entry per point) and that have no depth one
/// from PatchDisparity (config's patch_* settings), triangulated; none with
/// patch_half_size_px 0. @return how many got one.
int AddPatchDepths(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey, const std::vector<char>& needs_depth,
                   const RectifiedStereo& stereo, const RecognizerConfig& config, std::vector<StereoPoint>& points);

}  // namespace nextview::recognizer
