#include "common/sim/motion_noise.hpp"

namespace nextview::sim {

Eigen::Isometry3d MotionNoise::Apply(const Eigen::Isometry3d& X_world_camera_commanded) {
  const double dx = sigma_xy_m_ * rng_.Normal();
  const double dy = sigma_xy_m_ * rng_.Normal();
  const double dyaw = sigma_yaw_rad_ * rng_.Normal();
  Eigen::Isometry3d X_world_camera = X_world_camera_commanded;
  // Yaw about the world z axis through the camera, then the shift in the table plane.
  X_world_camera.linear() =
      Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_world_camera_commanded.linear();
  X_world_camera.translation() += Eigen::Vector3d(dx, dy, 0.0);
  return X_world_camera;
}

}  // namespace nextview::sim
