#include "components/recognizer/stereo_cloud.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

namespace nextview::recognizer {

std::vector<Eigen::Vector3f> StereoCloud(const sim::ImageU8& left_grey, const sim::ImageU8& right_grey,
                                         const StereoCalibration& calibration, const Eigen::Isometry3d& X_world_camera,
                                         const StereoCloudConfig& config, double* disparity_ms) {
  const auto start = std::chrono::steady_clock::now();
  cv::Mat left(left_grey.height, left_grey.width, CV_8UC1, const_cast<std::uint8_t*>(left_grey.data.data()));
  cv::Mat right(right_grey.height, right_grey.width, CV_8UC1, const_cast<std::uint8_t*>(right_grey.data.data()));
  const double scale = 1.0 / config.downscale;
  cv::Mat l = left, r = right;
  if (config.downscale > 1) {
    cv::resize(left, l, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(right, r, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  const int num_disparities = std::max(16, static_cast<int>(std::ceil(config.max_disparity_px * scale / 16.0)) * 16);
  const int block = config.block_size | 1;
  auto sgbm = cv::StereoSGBM::create(0, num_disparities, block, 8 * block * block, 32 * block * block, 1, 31, 10, 100,
                                     2, cv::StereoSGBM::MODE_SGBM);
  // SGBM leaves the left num_disparities columns without disparity (a pixel there could match
  // left of the right image). Padded on the left, a pixel at x gets the disparities up to x
  // searched in the right image, and up to num_disparities in the black padding, which the
  // match check below throws out: without it, a third of the view (224 of 640 px) measured
  // nothing for the OctoMap.
  const int pad = config.pad_left_border ? num_disparities : 0;
  cv::Mat l_padded = l, r_padded = r;
  if (pad > 0) {
    cv::copyMakeBorder(l, l_padded, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::copyMakeBorder(r, r_padded, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  cv::Mat padded_disparity;  // CV_16S, 4 fractional bits
  sgbm->compute(l_padded, r_padded, padded_disparity);
  const cv::Mat disparity = padded_disparity.colRange(pad, padded_disparity.cols);
  if (disparity_ms)
    *disparity_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  const auto& K = calibration.intrinsics;
  const double fx = K.fx * scale, fy = K.fy * scale;
  // Pixel centres stay integers at the coarse scale: x_full + 0.5 = (x_coarse + 0.5) / scale.
  const double cx = (K.cx + 0.5) * scale - 0.5, cy = (K.cy + 0.5) * scale - 0.5;
  const double fb = fx * calibration.baseline_m;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(static_cast<std::size_t>(disparity.rows) * static_cast<std::size_t>(disparity.cols) / 2);
  const Eigen::Matrix3d R = X_world_camera.rotation();
  const Eigen::Vector3d t = X_world_camera.translation();
  for (int y = 0; y < disparity.rows; ++y) {
    const std::int16_t* row = disparity.ptr<std::int16_t>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (row[x] <= 0) continue;
      const double d = row[x] / 16.0;
      if (d > x) continue;  // matched into the padding: not in the right image
      const double Z = fb / d;
      if (Z < config.min_range_m || Z > config.max_range_m) continue;
      const Eigen::Vector3d p_world = R * Eigen::Vector3d((x - cx) * Z / fx, (y - cy) * Z / fy, Z) + t;
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p_world.x()), static_cast<float>(p_world.y()),
                                     static_cast<float>(p_world.z())));
    }
  }
  pcl::PointCloud<pcl::PointXYZ> filtered;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(config.voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(filtered);
  std::vector<Eigen::Vector3f> points;
  points.reserve(filtered.size());
  for (const auto& p : filtered) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace nextview::recognizer
