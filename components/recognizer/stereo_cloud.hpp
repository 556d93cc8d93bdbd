#pragma once
/// @file
/// Dense stereo point cloud for the OctoMap: OpenCV StereoSGBM disparity of
/// the rectified pair (at half resolution: the OctoMap's voxels are centimetres), points
/// moved into the world frame, PCL VoxelGrid filtered. OpenCV's calib3d and PCL stay inside
/// stereo_cloud.cpp.

#include <Eigen/Geometry>
#include <vector>

#include "common/config/config.hpp"
#include "common/sim/image.hpp"
#include "components/recognizer/recognizer.hpp"

namespace nextview::recognizer {

struct StereoCloudConfig {
  /// Disparity is computed on images downscaled by this factor (1: full resolution).
  int downscale{2};
  /// Search range at full resolution (px); rounded up to SGBM's multiple of 16 after scaling.
  double max_disparity_px{224.0};
  int block_size{5};
  /// Pad the images on the left before matching, so that the left max_disparity_px columns,
  /// which SGBM leaves empty, get depth wherever the right camera sees them too.
  bool pad_left_border{true};
  double voxel_size_m{0.01};
  double min_range_m{0.2};
  double max_range_m{2.5};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("downscale", downscale, "disparity on images scaled down by this factor", Range<int>{1, 8});
    v("max_disparity_px", max_disparity_px, "largest disparity searched, full resolution (px)",
      Range<double>{16.0, 1024.0});
    v("block_size", block_size, "SGBM block size (odd)", Range<int>{1, 21});
    v("pad_left_border", pad_left_border,
      "pad the pair on the left, so that the left max_disparity_px columns get depth too");
    v("voxel_size_m", voxel_size_m, "voxel grid leaf size (m)", Range<double>{0.001, 1.0});
    v("min_range_m", min_range_m, "points nearer than this are dropped (m)", Range<double>{0.0, 100.0});
    v("max_range_m", max_range_m, "points further than this are dropped (m)", Range<double>{0.1, 100.0});
  }
};

/// Points (world frame, metres) of a rectified grey pair, voxel-filtered. Deterministic.
/// @param disparity_ms when given, receives the time of the disparity computation alone.
std::vector<Eigen::Vector3f> StereoCloud(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey,
                                         const StereoCalibration& calibration, const Eigen::Isometry3d& X_world_camera,
                                         const StereoCloudConfig& config, double* disparity_ms = nullptr);

}  // namespace nextview::recognizer
