#include "components/scene_model/markers.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace nextview::scene_model {

Ellipsoid CovarianceEllipsoid(const Eigen::Vector3d& center, const Eigen::Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (covariance + covariance.transpose()));
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);  // a rotation, not a reflection
  Ellipsoid e;
  e.center = center;
  e.orientation = Eigen::Quaterniond(axes).normalized();
  for (int i = 0; i < 3; ++i)
    e.diameters_m[i] = 2.0 * std::sqrt(kChiSquare3Quantile97 * std::max(eigen.eigenvalues()[i], 1e-12));
  return e;
}

SceneGlyphs MakeGlyphs(const estimation::Scene& scene, double rotation_scale_m_per_rad) {
  SceneGlyphs glyphs;
  for (const auto& object : scene.objects) {
    const auto& components = object.belief.components;
    if (components.empty()) continue;
    for (const auto& c : components) {
      ComponentGlyph g;
      g.instance_id = object.instance_id;
      g.class_id = c.class_id;
      g.weight = c.weight;
      const Eigen::Vector3d p = c.gaussian.mean.head<3>();
      const Eigen::Vector3d r = c.gaussian.mean.tail<3>();
      g.translation = CovarianceEllipsoid(p, c.gaussian.covariance.topLeftCorner<3, 3>());
      // Fig. 5: the unit rotation axis from the mean (any axis at the identity: z).
      const Eigen::Vector3d axis = r.norm() > 1e-9 ? Eigen::Vector3d(r.normalized()) : Eigen::Vector3d::UnitZ();
      g.axis_start_m = p;
      g.axis_end_m = p + rotation_scale_m_per_rad * axis;
      g.rotation = CovarianceEllipsoid(g.axis_end_m, rotation_scale_m_per_rad * rotation_scale_m_per_rad *
                                                         c.gaussian.covariance.bottomRightCorner<3, 3>());
      glyphs.components.push_back(g);
    }
    const auto histogram = estimation::ClassHistogram(object.belief);
    ObjectLabel label;
    label.instance_id = object.instance_id;
    for (const auto& h : histogram)
      if (h.probability > label.probability) {
        label.probability = h.probability;
        label.class_id = h.class_id;
      }
    label.position_m = estimation::ComputeMoments(object.belief).mean.head<3>();
    glyphs.labels.push_back(label);
  }
  return glyphs;
}

}  // namespace nextview::scene_model
