#include "components/scene_model/markers.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "common/estimation/check.hpp"
#include "common/sim/database.hpp"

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

const estimation::MixtureComponent& DominantComponent(const estimation::GaussianMixture& mixture) {
  NEXTVIEW_EST_CHECK(!mixture.components.empty(), "DominantComponent of an empty mixture");
  // max_element keeps the first of equal weights.
  return *std::max_element(mixture.components.begin(), mixture.components.end(),
                           [](const auto& a, const auto& b) { return a.weight < b.weight; });
}

std::string ObjectFrameName(estimation::InstanceId instance_id) { return "object_" + std::to_string(instance_id); }

std::vector<ObjectFrame> MakeObjectFrames(const estimation::Scene& scene) {
  std::vector<ObjectFrame> frames;
  for (const auto& object : scene.objects) {
    if (object.belief.components.empty()) continue;
    frames.push_back(
        {object.instance_id, estimation::IsometryFromPose(DominantComponent(object.belief).gaussian.mean)});
  }
  return frames;
}

ClassGeometryLookup CatalogueGeometry() {
  static const auto table = [] {
    auto t = std::make_shared<std::map<estimation::ClassId, ClassGeometry>>();
    for (const auto& c : sim::CatalogueClasses()) {
      ClassGeometry g;
      switch (c.kind) {
        case sim::ShapeKind::kBox:
          g.kind = ClassGeometry::Kind::kBox;
          g.half_extents_m = c.shape.half_extents_m;
          break;
        case sim::ShapeKind::kCylinder:
          g.kind = ClassGeometry::Kind::kCylinder;
          g.radius_m = c.shape.radius_m;
          g.height_m = c.shape.height_m;
          break;
        case sim::ShapeKind::kBottle:
          g.kind = ClassGeometry::Kind::kRevolved;
          g.profile_m = c.profile_m;
          break;
      }
      (*t)[c.id] = std::move(g);
    }
    return std::shared_ptr<const std::map<estimation::ClassId, ClassGeometry>>(std::move(t));
  }();
  return [table = table](estimation::ClassId id) -> const ClassGeometry* {
    const auto it = table->find(id);
    return it == table->end() ? nullptr : &it->second;
  };
}

std::vector<Eigen::Vector3d> RevolvedProfileMesh(std::span<const Eigen::Vector2d> profile_m, int segments) {
  NEXTVIEW_EST_CHECK(profile_m.size() >= 2 && segments >= 3, "RevolvedProfileMesh needs 2 profile points, 3 segments");
  // One table of directions, so the vertices two triangles share are bit-identical.
  std::vector<Eigen::Vector2d> direction(static_cast<std::size_t>(segments));
  for (int j = 0; j < segments; ++j) {
    const double a = 2.0 * estimation::kPi * j / segments;
    direction[static_cast<std::size_t>(j)] = {std::cos(a), std::sin(a)};
  }
  const auto vertex = [&](const Eigen::Vector2d& rz, int j) {
    const Eigen::Vector2d& d = direction[static_cast<std::size_t>(j % segments)];
    return Eigen::Vector3d(rz.x() * d.x(), rz.x() * d.y(), rz.y());
  };
  std::vector<Eigen::Vector3d> mesh;
  const auto triangle = [&mesh](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    mesh.insert(mesh.end(), {a, b, c});
  };
  for (std::size_t i = 0; i + 1 < profile_m.size(); ++i) {
    const Eigen::Vector2d &lower = profile_m[i], &upper = profile_m[i + 1];
    for (int j = 0; j < segments; ++j) {
      // Quad a b (lower ring, counter-clockwise about z), c d (upper ring): seen from outside
      // a -> b -> c turns counter-clockwise. A ring of radius 0 is a point: one triangle.
      const Eigen::Vector3d a = vertex(lower, j), b = vertex(lower, j + 1);
      const Eigen::Vector3d c = vertex(upper, j + 1), d = vertex(upper, j);
      if (lower.x() > 0.0) triangle(a, b, c);
      if (upper.x() > 0.0) triangle(a, c, d);
    }
  }
  const Eigen::Vector2d &bottom = profile_m.front(), &top = profile_m.back();
  for (int j = 0; j < segments; ++j) {
    if (bottom.x() > 0.0) triangle({0.0, 0.0, bottom.y()}, vertex(bottom, j + 1), vertex(bottom, j));  // normal -z
    if (top.x() > 0.0) triangle({0.0, 0.0, top.y()}, vertex(top, j), vertex(top, j + 1));              // normal +z
  }
  return mesh;
}

std::vector<ShapeGlyph> MakeShapeGlyphs(const estimation::Scene& scene, const ClassGeometryLookup& geometry,
                                        int mesh_segments) {
  std::vector<ShapeGlyph> glyphs;
  for (const auto& object : scene.objects) {
    if (object.belief.components.empty()) continue;
    ShapeGlyph glyph;
    glyph.instance_id = object.instance_id;
    for (const auto& h : estimation::ClassHistogram(object.belief))
      if (h.probability > glyph.probability) {
        glyph.probability = h.probability;
        glyph.class_id = h.class_id;
      }
    const ClassGeometry* g = geometry ? geometry(glyph.class_id) : nullptr;
    if (g == nullptr) continue;
    glyph.kind = g->kind;
    glyph.X_world_object = estimation::IsometryFromPose(DominantComponent(object.belief).gaussian.mean);
    switch (g->kind) {
      case ClassGeometry::Kind::kBox:
        glyph.scale_m = 2.0 * g->half_extents_m;
        break;
      case ClassGeometry::Kind::kCylinder:
        glyph.scale_m = {2.0 * g->radius_m, 2.0 * g->radius_m, g->height_m};
        break;
      case ClassGeometry::Kind::kRevolved:
        glyph.scale_m = Eigen::Vector3d::Ones();
        glyph.triangles_object_m = RevolvedProfileMesh(g->profile_m, mesh_segments);
        break;
    }
    glyphs.push_back(std::move(glyph));
  }
  return glyphs;
}

Rgb GoldenRatioColour(double index) {
  const double h = std::fmod(index * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  return {0.2 + 0.8 * r, 0.2 + 0.8 * g, 0.2 + 0.8 * b};
}

Rgb ClassColour(estimation::ClassId class_id) { return GoldenRatioColour(class_id + 0.5); }

double ShapeAlpha(double probability) { return std::clamp(probability, 0.3, 1.0); }

}  // namespace nextview::scene_model
