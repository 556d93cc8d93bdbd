#pragma once
/// @file
/// Registration of a measurement to the model (beyond the paper). The robot's true camera pose
/// after a move differs from the commanded one by the motion noise (paper V.C: 16.8 mm, 0.019
/// rad), so every detection of that view is off by one common rigid error. The transition
/// update (Eq. 14) only widens the covariances for it; here the common error is estimated from
/// the detections that match existing hypotheses (same most probable class, within a gate),
/// as a rigid motion about the world z axis plus a height offset, and removed from every
/// detection of the view before the Bayes update, so the model stays in the frame of the
/// first view instead of averaging the views' errors. The estimate's own uncertainty is added
/// to the detections' translation covariances.

#include <vector>

#include "common/estimation/scene.hpp"

namespace nextview::scene_model {

struct RegistrationConfig {
  /// A detection pairs with the nearest hypothesis of its most probable class within this (m).
  double gate_m{0.08};
  /// Pairs whose residual after the first fit exceeds this are dropped before the refit (m).
  double inlier_m{0.02};
  /// Corrections larger than these are not believed (no registration).
  double max_shift_m{0.12};
  double max_yaw_rad{0.12};
  /// Fewer pairs than this: translation only; fewer than one: nothing.
  int min_pairs_for_yaw{3};
};

struct Registration {
  int pairs{0};
  bool applied{false};
  Eigen::Vector3d shift_m{Eigen::Vector3d::Zero()};
  double yaw_rad{0.0};
};

/// Estimates the correction from `detections` to `scene` and applies it to `detections`.
/// Deterministic; leaves the detections unchanged when nothing matches or the correction is
/// implausible.
Registration RegisterToModel(const estimation::Scene& scene, std::vector<estimation::Detection>& detections,
                             const RegistrationConfig& config);

}  // namespace nextview::scene_model
