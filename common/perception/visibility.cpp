#include "common/perception/visibility.hpp"

#include <algorithm>
#include <cmath>

namespace nextview::perception {

std::vector<std::uint32_t> VisibleFeatureIndices(const sim::ObjectClass& object_class,
                                                 const Eigen::Isometry3d& X_world_object, const ViewGeometry& view) {
  std::vector<std::uint32_t> visible;
  const Eigen::Isometry3d X_camera_object = view.X_world_camera.inverse() * X_world_object;
  const Eigen::Matrix3f R = X_camera_object.rotation().cast<float>();
  const Eigen::Vector3f t = X_camera_object.translation().cast<float>();
  const float cos_max = static_cast<float>(std::cos(view.max_view_angle_rad));
  const auto& K = view.intrinsics;
  const float u_max = static_cast<float>(K.width - 1 - view.border_px);
  const float v_max = static_cast<float>(K.height - 1 - view.border_px);
  const float border = static_cast<float>(view.border_px);
  const float max_range = static_cast<float>(view.max_range_m);
  const float metres_per_px = object_class.px_per_m > 0 ? static_cast<float>(1.0 / object_class.px_per_m) : 0.0f;
  for (std::uint32_t i = 0; i < object_class.features.size(); ++i) {
    const auto& f = object_class.features[i];
    const Eigen::Vector3f p = R * f.p_object_m + t;  // camera frame
    if (p.z() <= 1e-3f) continue;
    const float range = p.norm();
    if (range > max_range) continue;
    // Facing: the normal points towards the camera (which sits at the camera-frame origin).
    const float cos_angle = -(R * f.n_object).dot(p) / range;
    if (cos_angle < cos_max) continue;
    const float u = static_cast<float>(K.fx) * p.x() / p.z() + static_cast<float>(K.cx);
    const float v = static_cast<float>(K.fy) * p.y() / p.z() + static_cast<float>(K.cy);
    if (u < border || v < border || u > u_max || v > v_max) continue;
    const float size_px = static_cast<float>(K.fx) * f.size_px * metres_per_px / p.z() * std::sqrt(cos_angle);
    if (size_px < view.min_feature_size_px) continue;
    visible.push_back(i);
  }
  return visible;
}

namespace {

/// Clips the parameter interval [t0, t1] of p + t d to the slab |x| <= h along one axis.
bool ClipSlab(double p, double d, double h, double& t0, double& t1) {
  if (std::abs(d) < 1e-15) return std::abs(p) <= h;
  double a = (-h - p) / d, b = (h - p) / d;
  if (a > b) std::swap(a, b);
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}

}  // namespace

bool RayHitsShape(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world,
                  const estimation::ObjectShape& shape, const Eigen::Isometry3d& X_world_shape, double shrink_m) {
  const Eigen::Isometry3d X_shape_world = X_world_shape.inverse();
  const Eigen::Vector3d p = X_shape_world * from_world;
  const Eigen::Vector3d d = X_shape_world.linear() * (to_world - from_world);
  // Open segment: ignore the very ends, where the ray starts (camera) and ends (the feature).
  constexpr double kEnd = 1e-6;
  double t0 = kEnd, t1 = 1.0 - kEnd;
  if (shape.kind == estimation::ObjectShape::Kind::kBox) {
    const Eigen::Vector3d h = (shape.half_extents_m.array() - shrink_m).cwiseMax(1e-4).matrix();
    for (int axis = 0; axis < 3; ++axis) {
      if (!ClipSlab(p(axis), d(axis), h(axis), t0, t1)) return false;
    }
    return true;
  }
  const double radius = std::max(shape.radius_m - shrink_m, 1e-4);
  const double half_height = std::max(0.5 * shape.height_m - shrink_m, 1e-4);
  if (!ClipSlab(p.z(), d.z(), half_height, t0, t1)) return false;
  // |p_xy + t d_xy|^2 <= r^2: a quadratic in t.
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2.0 * (p.x() * d.x() + p.y() * d.y());
  const double c = p.x() * p.x() + p.y() * p.y() - radius * radius;
  if (a < 1e-15) return c <= 0.0;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  t0 = std::max(t0, (-b - sq) / (2.0 * a));
  t1 = std::min(t1, (-b + sq) / (2.0 * a));
  return t0 <= t1;
}

}  // namespace nextview::perception
