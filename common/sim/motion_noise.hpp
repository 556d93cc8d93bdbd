#pragma once
/// @file
/// The simulated robot's transition noise (paper Section V.C, Eq. 14): where the camera really
/// ends up after a move, for every simulated part that moves the camera.

#include <Eigen/Geometry>
#include <cstdint>

#include "common/sim/rng.hpp"

namespace nextview::sim {

/// Gaussian in world x and y and about the world z axis through the camera; seeded, so a run
/// is reproduced by its seed. Not thread-safe.
class MotionNoise {
 public:
  MotionNoise(std::uint64_t seed, double sigma_xy_m, double sigma_yaw_rad)
      : rng_(seed), sigma_xy_m_(sigma_xy_m), sigma_yaw_rad_(sigma_yaw_rad) {}
  /// Where the camera really ends up when commanded to `X_world_camera_commanded`; with both
  /// sigmas 0, exactly there. Each call draws three normals.
  Eigen::Isometry3d Apply(const Eigen::Isometry3d& X_world_camera_commanded);

 private:
  Rng rng_;
  double sigma_xy_m_;
  double sigma_yaw_rad_;
};

}  // namespace nextview::sim
