#include "components/recognizer/stereo_matching.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "components/recognizer/opencv_image.hpp"
#include "components/recognizer/view_model.hpp"

namespace nextview::recognizer {
namespace {

/// cv::SIFT::create's settings besides the contrast threshold: keep every keypoint, OpenCV's
/// default three layers per octave.
constexpr int kSiftAllFeatures = 0;
constexpr int kSiftOctaveLayers = 3;
/// PatchDisparity: a patch whose grey-level variance is below this (a spread under 2 grey
/// levels) has nothing to correlate.
constexpr double kMinPatchVariance = 4.0;
/// A right patch whose squared deviations sum to less than this is flat: its correlation is
/// the lowest possible (-1).
constexpr double kFlatPatchNorm = 1e-9;
/// The best correlation must beat every one at least this far from it (px).
constexpr int kUniqueDistance_px = 2;
/// A sub-pixel peak needs a neighbour on either side: a search range of 3 disparities or more.
constexpr int kMinSearchSpan_px = 2;

/// The right keypoints by the image row nearest their centre.
std::vector<std::vector<int>> KeypointsByRow(const std::vector<cv::KeyPoint>& keypoints, int height) {
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(height));
  for (std::size_t j = 0; j < keypoints.size(); ++j) {
    const int r = std::clamp(static_cast<int>(std::lround(keypoints[j].pt.y)), 0, height - 1);
    rows[static_cast<std::size_t>(r)].push_back(static_cast<int>(j));
  }
  return rows;
}

/// Squared L2 distance of two SIFT descriptors.
double DescriptorDistance2(const float* a, const float* b) {
  double dist = 0;
  for (int k = 0; k < kSiftDescriptorSize; ++k) {
    const double e = a[k] - b[k];
    dist += e * e;
  }
  return dist;
}

/// The index of left keypoint i's right partner, or nothing when no right keypoint on its
/// row is within the disparity limits or the nearest is not clearly nearer than the second.
std::optional<int> RightPartner(const ImageFeatures& left, const ImageFeatures& right,
                                const std::vector<std::vector<int>>& right_rows, std::size_t i, int height,
                                const RecognizerConfig& config) {
  const int row_span = static_cast<int>(std::ceil(config.stereo_row_tolerance_px)) + 1;
  const double ul = left.keypoints[i].pt.x, vl = left.keypoints[i].pt.y;
  const int r0 = static_cast<int>(std::lround(vl));
  double best = std::numeric_limits<double>::infinity(), second = best;
  int best_j = -1;
  const float* a = left.descriptors.ptr<float>(static_cast<int>(i));
  for (int r = std::max(0, r0 - row_span); r <= std::min(height - 1, r0 + row_span); ++r)
    for (int j : right_rows[static_cast<std::size_t>(r)]) {
      const double d = ul - right.keypoints[static_cast<std::size_t>(j)].pt.x;
      if (d < config.min_disparity_px || d > config.max_disparity_px) continue;
      if (std::abs(right.keypoints[static_cast<std::size_t>(j)].pt.y - vl) > config.stereo_row_tolerance_px) continue;
      const double dist = DescriptorDistance2(a, right.descriptors.ptr<float>(j));
      if (dist < best) {
        second = best;
        best = dist;
        best_j = j;
      } else if (dist < second) {
        second = dist;
      }
    }
  if (best_j < 0 || best >= config.stereo_ratio * config.stereo_ratio * second) return std::nullopt;
  return best_j;
}

}  // namespace

cv::Ptr<cv::SIFT> MakeSift(const RecognizerConfig& config) {
  return cv::SIFT::create(kSiftAllFeatures, kSiftOctaveLayers, config.sift_contrast_threshold);
}

ImageFeatures DetectFeatures(cv::SIFT& sift, const sim::ImageU8& grey) {
  ImageFeatures features;
  sift.detectAndCompute(WrapImage(grey), cv::noArray(), features.keypoints, features.descriptors);
  return features;
}

Eigen::Vector3d RectifiedStereo::PointAt(double u, double v, double d) const {
  const double Z = fx_baseline_px_m / d;
  return Eigen::Vector3d((u - intrinsics.cx) * Z / intrinsics.fx, (v - intrinsics.cy) * Z / intrinsics.fy, Z);
}

RectifiedStereo MakeRectifiedStereo(const StereoCalibration& calibration) {
  return {calibration.intrinsics, calibration.intrinsics.fx * calibration.baseline_m};
}

std::vector<StereoPoint> MatchStereo(const ImageFeatures& left, const ImageFeatures& right,
                                     const RectifiedStereo& stereo, const RecognizerConfig& config) {
  const int height = stereo.intrinsics.height;
  const std::vector<std::vector<int>> right_rows = KeypointsByRow(right.keypoints, height);
  std::vector<StereoPoint> points;
  points.reserve(left.keypoints.size());
  for (std::size_t i = 0; i < left.keypoints.size(); ++i) {
    const std::optional<int> j = RightPartner(left, right, right_rows, i, height, config);
    if (!j) continue;
    const cv::Point2f& pt_left = left.keypoints[i].pt;
    const cv::Point2f& pt_right = right.keypoints[static_cast<std::size_t>(*j)].pt;
    const double ul = pt_left.x, vl = pt_left.y;
    StereoPoint p;
    p.u = ul;
    p.v = (vl + pt_right.y) / 2;
    p.d = ul - pt_right.x;
    p.p_camera_m = stereo.PointAt(p.u, p.v, p.d);
    p.left_index = static_cast<int>(i);
    points.push_back(p);
  }
  return points;
}

void AppendUnpairedKeypoints(const std::vector<cv::KeyPoint>& left_keypoints, std::vector<StereoPoint>& points) {
  std::vector<char> paired(left_keypoints.size(), 0);
  for (const auto& p : points) paired[static_cast<std::size_t>(p.left_index)] = 1;
  for (std::size_t i = 0; i < left_keypoints.size(); ++i) {
    if (paired[i]) continue;
    StereoPoint p;
    p.u = left_keypoints[i].pt.x;
    p.v = left_keypoints[i].pt.y;
    p.has_depth = false;
    p.left_index = static_cast<int>(i);
    points.push_back(p);
  }
}

std::optional<double> PatchDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v, double min_d,
                                     double max_d, int half, double min_ncc, double margin) {
  if (v - half < 0 || v + half >= left.rows || u - half < 0 || u + half >= left.cols) return std::nullopt;
  const int d_lo = std::max(0, static_cast<int>(std::ceil(min_d)));
  const int d_hi = std::min(u - half, static_cast<int>(std::floor(max_d)));
  if (d_hi - d_lo < kMinSearchSpan_px) return std::nullopt;
  const int side = 2 * half + 1, n = side * side;
  std::vector<double> l(static_cast<std::size_t>(n));
  double mean = 0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const double a = left.at<std::uint8_t>(v - half + y, u - half + x);
      l[static_cast<std::size_t>(y * side + x)] = a;
      mean += a;
    }
  mean /= n;
  double l_norm = 0;
  for (double& a : l) {
    a -= mean;
    l_norm += a * a;
  }
  if (l_norm < n * kMinPatchVariance) return std::nullopt;
  std::vector<double> ncc(static_cast<std::size_t>(d_hi - d_lo + 1));
  for (int d = d_lo; d <= d_hi; ++d) {
    double sr = 0, srr = 0, slr = 0;
    for (int y = 0; y < side; ++y) {
      const std::uint8_t* row = right.ptr<std::uint8_t>(v - half + y) + (u - d - half);
      const double* lr = &l[static_cast<std::size_t>(y * side)];
      for (int x = 0; x < side; ++x) {
        const double r = row[x];
        sr += r;
        srr += r * r;
        slr += lr[x] * r;  // l has zero mean: sum l (r - mean r) = sum l r
      }
    }
    const double r_norm = srr - sr * sr / n;
    ncc[static_cast<std::size_t>(d - d_lo)] = r_norm > kFlatPatchNorm ? slr / std::sqrt(l_norm * r_norm) : -1.0;
  }
  const auto best_it = std::max_element(ncc.begin(), ncc.end());
  const int best = static_cast<int>(best_it - ncc.begin());
  if (*best_it < min_ncc || best == 0 || best + 1 == static_cast<int>(ncc.size())) return std::nullopt;
  for (int k = 0; k < static_cast<int>(ncc.size()); ++k)
    if (std::abs(k - best) >= kUniqueDistance_px && ncc[static_cast<std::size_t>(k)] > *best_it - margin)
      return std::nullopt;
  // Parabola through the peak and its neighbours.
  const double a = ncc[static_cast<std::size_t>(best - 1)], b = *best_it, c = ncc[static_cast<std::size_t>(best + 1)];
  const double denominator = a - 2 * b + c;
  const double offset = denominator < 0 ? std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5) : 0.0;
  return d_lo + best + offset;
}

int AddPatchDepths(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey, const std::vector<char>& needs_depth,
                   const RectifiedStereo& stereo, const RecognizerConfig& config, std::vector<StereoPoint>& points) {
  if (config.patch_half_size_px <= 0) return 0;  // off
  const cv::Mat left = WrapImage(left_grey), right = WrapImage(right_grey);
  int added = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    StereoPoint& p = points[i];
    if (!needs_depth[i] || p.has_depth) continue;
    const auto d = PatchDisparity(left, right, static_cast<int>(std::lround(p.u)), static_cast<int>(std::lround(p.v)),
                                  config.min_disparity_px, config.max_disparity_px, config.patch_half_size_px,
                                  config.patch_min_ncc, config.patch_unique_margin);
    if (!d) continue;
    p.d = *d;
    p.has_depth = true;
    p.p_camera_m = stereo.PointAt(p.u, p.v, p.d);
    ++added;
  }
  return added;
}

}  // namespace nextview::recognizer
