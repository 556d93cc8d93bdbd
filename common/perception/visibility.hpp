#pragma once
/// @file
/// Which model features a camera can see (paper IV.B: the predicted observation counts the
/// features expected visible), and ray-shape occlusion tests. Shared by the recognizer
/// (expected features of a detection) and the planner (predicted measurements).

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "common/estimation/geometry.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"

namespace nextview::perception {

struct ViewGeometry {
  sim::CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};  ///< optical frame
  double max_range_m{3.0};
  /// A SIFT feature whose projected diameter is smaller than this is not found again.
  double min_feature_size_px{2.5};
  /// Features seen more obliquely than this (normal vs direction to the camera) are lost.
  double max_view_angle_rad{1.2};
  /// Keypoints this close to the image border are not detected (SIFT needs a patch).
  double border_px{8.0};
};

/// The view from X_world_camera with a component's visibility limits: any config with
/// max_range_m, min_feature_size_px and max_view_angle_rad (recognizer, planner, calibration).
template <class VisibilityConfig>
ViewGeometry MakeViewGeometry(const sim::CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_world_camera,
                              const VisibilityConfig& config) {
  ViewGeometry view;
  view.intrinsics = intrinsics;
  view.X_world_camera = X_world_camera;
  view.max_range_m = config.max_range_m;
  view.min_feature_size_px = config.min_feature_size_px;
  view.max_view_angle_rad = config.max_view_angle_rad;
  return view;
}

/// Indices into object_class.features of the features inside the image and range, facing
/// the camera within max_view_angle_rad, whose projected size (foreshortened) is at least
/// min_feature_size_px. Self-occlusion of convex shapes is covered by the facing test;
/// occlusion by other objects is the caller's (RayHitsShape).
std::vector<std::uint32_t> VisibleFeatureIndices(const sim::ObjectClass& object_class,
                                                 const Eigen::Isometry3d& X_world_object, const ViewGeometry& view);

/// Whether the open segment from -> to passes through the shape at X_world_shape, shrunk by
/// shrink_m on every side (so a point on a shape's own surface does not occlude itself).
/// Boxes by the slab test, cylinders (the bounding cylinder of bottles) exactly.
bool RayHitsShape(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world,
                  const estimation::ObjectShape& shape, const Eigen::Isometry3d& X_world_shape,
                  double shrink_m = 0.002);

}  // namespace nextview::perception
