#pragma once
/// @file
/// What scene_model/markers shows, as plain geometry: per mixture component
/// the 97% ellipsoid of the translation, and, as in the paper's Fig. 5, the rotation axis
/// e = r/|r| drawn from the mean with the 97% ellipsoid of the rotation vector's covariance
/// at its tip (rad shown as metres times rotation_scale_m_per_rad). The node turns this into
/// visualization_msgs/MarkerArray.

#include <Eigen/Geometry>
#include <vector>

#include "common/estimation/scene.hpp"

namespace nextview::scene_model {

/// chi^2 quantile, 3 dof, p = 0.97: the ellipsoid {x : x^T S^-1 x <= k} holds 97%.
inline constexpr double kChiSquare3Quantile97 = 8.947287;

struct Ellipsoid {
  Eigen::Vector3d center{Eigen::Vector3d::Zero()};
  /// Columns of the rotation are the principal axes (right-handed).
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};
  /// Full axis lengths (the SPHERE marker's scale).
  Eigen::Vector3d diameters_m{Eigen::Vector3d::Zero()};
};

/// The 97% ellipsoid of N(center, covariance). Eigenvalues are floored at 1e-12 (a flat
/// ellipsoid still gets a visible thickness). @pre covariance symmetric.
Ellipsoid CovarianceEllipsoid(const Eigen::Vector3d& center, const Eigen::Matrix3d& covariance);

struct ComponentGlyph {
  estimation::InstanceId instance_id{0};
  estimation::ClassId class_id{0};
  /// Joint mixture weight (transparency).
  double weight{0};
  Ellipsoid translation;
  /// Rotation axis from the mean (unit axis times rotation_scale_m_per_rad).
  Eigen::Vector3d axis_start_m{Eigen::Vector3d::Zero()}, axis_end_m{Eigen::Vector3d::Zero()};
  Ellipsoid rotation;
};

struct ObjectLabel {
  estimation::InstanceId instance_id{0};
  estimation::ClassId class_id{0};  ///< most probable class
  double probability{0};
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
};

struct SceneGlyphs {
  std::vector<ComponentGlyph> components;
  std::vector<ObjectLabel> labels;
};

SceneGlyphs MakeGlyphs(const estimation::Scene& scene, double rotation_scale_m_per_rad = 0.1);

}  // namespace nextview::scene_model
