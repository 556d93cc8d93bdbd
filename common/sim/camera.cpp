#include "common/sim/camera.hpp"

#include <cmath>
#include <cstdlib>

namespace nextview::sim {

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Matrix4d ProjectionFromIntrinsics(const CameraIntrinsics& k, double near_m, double far_m) {
  // Window x of pixel centre u is u + 0.5, so x_ndc = 2 (u + 0.5) / W - 1; the same for y
  // with image rows going up the window, which keeps row 0 first in glReadPixels' output.
  // w_clip = z (optical frame looks along +z).
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * k.fx / k.width;
  P(0, 2) = 2.0 * (k.cx + 0.5) / k.width - 1.0;
  P(1, 1) = 2.0 * k.fy / k.height;
  P(1, 2) = 2.0 * (k.cy + 0.5) / k.height - 1.0;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P;
}

void StereoCameraConfig::Validate() const {
  if (far_m <= near_m) throw config::ConfigError("far_m", "must be greater than near_m");
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (!(x.norm() > 1e-9)) std::abort();  // looking straight up or down: no horizontal x
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = eye;
  return X;
}

std::vector<Viewpoint> MakeViewpoints(const ViewpointConfig& c) {
  std::vector<Viewpoint> viewpoints;
  for (int ring = 0; ring < c.rings; ++ring) {
    for (int k = 0; k < c.count; ++k) {
      const double azimuth = c.first_azimuth_rad + 2.0 * 3.14159265358979323846 * k / c.count;
      const Eigen::Vector3d eye(c.radius_m * std::cos(azimuth), c.radius_m * std::sin(azimuth),
                                c.height_m + ring * c.ring_height_step_m);
      viewpoints.push_back({static_cast<std::uint32_t>(ring * c.count + k + 1), azimuth,
                            LookAt(eye, Eigen::Vector3d(0, 0, c.target_z_m))});
    }
  }
  return viewpoints;
}

}  // namespace nextview::sim
