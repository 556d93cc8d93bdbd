#pragma once
/// @file
/// Camera model of the simulated stereo head and the viewpoints around the table.
/// Optical frame: x right, y down, z forward; a pixel's centre has integer coordinates
/// (OpenCV's convention), so u = fx * x / z + cx.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "common/config/config.hpp"

namespace nextview::sim {

/// Pinhole intrinsics (pixels) of one camera, no distortion.
struct CameraIntrinsics {
  int width{640};
  int height{480};
  double fx{525.0}, fy{525.0};
  double cx{319.5}, cy{239.5};

  /// The 3x3 camera matrix K.
  [[nodiscard]] Eigen::Matrix3d K() const;
  /// Pixel of a point in the optical frame. @pre p.z() > 0.
  [[nodiscard]] Eigen::Vector2d Project(const Eigen::Vector3d& p_camera_m) const;
};

/// OpenGL projection matrix equivalent to K exactly: with the renderer's viewport, a point
/// lands on the pixel Project() gives; window row 0 is image row 0 (the image is not
/// flipped), and NDC depth maps [near_m, far_m] to [-1, 1]. Applies to optical-frame points.
Eigen::Matrix4d ProjectionFromIntrinsics(const CameraIntrinsics& intrinsics, double near_m, double far_m);

/// The simulated stereo head: two identical cameras, the right one `baseline_m` along the
/// left one's x axis (so disparity = fx * baseline / Z), plus lighting and sensor noise.
struct StereoCameraConfig {
  int width{640};
  int height{480};
  double fx{525.0};
  double fy{525.0};
  double cx{319.5};
  double cy{239.5};
  double baseline_m{0.12};
  double near_m{0.05};
  double far_m{10.0};
  /// Standard deviation of the additive Gaussian pixel noise, in grey levels (0..255).
  double noise_sigma{2.0};
  /// Light: ambient fraction and a directional light (elevation/azimuth in the world frame).
  double ambient{0.35};
  double light_elevation_rad{1.1};
  double light_azimuth_rad{0.6};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("width", width, "image width (px)", Range<int>{16, 8192});
    v("height", height, "image height (px)", Range<int>{16, 8192});
    v("fx", fx, "focal length x (px)", Range<double>{1.0, 1e5});
    v("fy", fy, "focal length y (px)", Range<double>{1.0, 1e5});
    v("cx", cx, "principal point x (px; pixel centres are integers)", Range<double>{-1e4, 1e4});
    v("cy", cy, "principal point y (px)", Range<double>{-1e4, 1e4});
    v("baseline_m", baseline_m, "stereo baseline: right camera along the left's x axis (m)", Range<double>{0.001, 2.0});
    v("near_m", near_m, "near clipping distance (m)", Range<double>{0.001, 10.0});
    v("far_m", far_m, "far clipping distance (m)", Range<double>{0.1, 1000.0});
    v("noise_sigma", noise_sigma, "Gaussian pixel noise, grey levels", Range<double>{0.0, 50.0});
    v("ambient", ambient, "ambient light fraction", Range<double>{0.0, 1.0});
    v("light_elevation_rad", light_elevation_rad, "directional light elevation above the table",
      Range<double>{0.0, 1.5708});
    v("light_azimuth_rad", light_azimuth_rad, "directional light azimuth in the world frame",
      Range<double>{-6.2832, 6.2832});
  }
  /// @throws config::ConfigError when far_m <= near_m.
  void Validate() const;
  [[nodiscard]] CameraIntrinsics Intrinsics() const { return {width, height, fx, fy, cx, cy}; }
};

/// Pose (camera -> world) of a camera at `eye` looking at `target`, image x horizontal.
/// @pre target != eye and the view direction is not vertical.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_world_eye_m, const Eigen::Vector3d& p_world_target_m);

/// Viewpoints on circles around the table centre, as in the paper's Fig. 4b.
struct ViewpointConfig {
  int count{8};
  double radius_m{0.8};
  double height_m{0.6};
  /// Height of the point looked at, above the table centre.
  double target_z_m{0.05};
  /// Azimuth of viewpoint 1; the others follow counter-clockwise seen from above.
  double first_azimuth_rad{0.0};
  /// More candidates: further rings, each `ring_height_step_m` higher.
  int rings{1};
  double ring_height_step_m{0.2};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("count", count, "viewpoints per ring", Range<int>{1, 360});
    v("radius_m", radius_m, "distance from the table centre (m)", Range<double>{0.05, 20.0});
    v("height_m", height_m, "camera height above the table (m)", Range<double>{0.0, 10.0});
    v("target_z_m", target_z_m, "height of the point looked at (m)", Range<double>{-1.0, 2.0});
    v("first_azimuth_rad", first_azimuth_rad, "azimuth of viewpoint 1", Range<double>{-6.2832, 6.2832});
    v("rings", rings, "number of rings", Range<int>{1, 10});
    v("ring_height_step_m", ring_height_step_m, "height between rings (m)", Range<double>{0.0, 5.0});
  }
};

struct Viewpoint {
  std::uint32_t id{0};  ///< 1-based: ring r, index k -> r * count + k + 1
  double azimuth_rad{0};
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};  ///< left optical frame
};

std::vector<Viewpoint> MakeViewpoints(const ViewpointConfig& config);

}  // namespace nextview::sim
