#include "common/estimation/geometry.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "common/estimation/check.hpp"
#include "common/estimation/errors.hpp"

namespace nextview::estimation {
namespace {

// A shape placed in the world, shrunk, ready for support queries.
struct Placed {
  bool is_box{true};
  Eigen::Matrix3d R_world_object{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d p_world_object{Eigen::Vector3d::Zero()};
  Eigen::Vector3d half_extents{Eigen::Vector3d::Zero()};
  double radius{0.0};
  double half_height{0.0};
};

// Shrinks by `shrink_m`, but never below half the size, so a shape cannot vanish.
double Shrunk(double size, double shrink_m) { return std::max(size - shrink_m, 0.5 * size); }

Placed Place(const ObjectShape& shape, const Vector6d& X_world_object, double shrink_m) {
  Placed p;
  p.is_box = shape.kind == ObjectShape::Kind::kBox;
  p.R_world_object = RotationMatrixFromRotationVector(X_world_object.tail<3>());
  p.p_world_object = X_world_object.head<3>();
  if (p.is_box) {
    for (int i = 0; i < 3; ++i) p.half_extents(i) = Shrunk(shape.half_extents_m(i), shrink_m);
  } else {
    p.radius = Shrunk(shape.radius_m, shrink_m);
    p.half_height = Shrunk(0.5 * shape.height_m, shrink_m);
  }
  return p;
}

Eigen::Vector3d Support(const Placed& p, const Eigen::Vector3d& d_world) {
  const Eigen::Vector3d d = p.R_world_object.transpose() * d_world;
  Eigen::Vector3d local;
  if (p.is_box) {
    for (int i = 0; i < 3; ++i) local(i) = d(i) >= 0.0 ? p.half_extents(i) : -p.half_extents(i);
  } else {
    const double radial = std::hypot(d.x(), d.y());
    const double scale = radial > 1e-12 ? p.radius / radial : 0.0;
    local << scale * d.x(), scale * d.y(), d.z() >= 0.0 ? p.half_height : -p.half_height;
  }
  return p.p_world_object + p.R_world_object * local;
}

// GJK boolean intersection test on the Minkowski difference A - B. The simplex is kept
// oldest first, newest last.
class Gjk {
 public:
  Gjk(const Placed& a, const Placed& b) : a_(a), b_(b) {}

  bool Intersect() {
    Eigen::Vector3d d = a_.p_world_object - b_.p_world_object;
    if (d.squaredNorm() < kTiny) return true;  // both shapes contain their centre
    simplex_[0] = MinkowskiSupport(d);
    n_ = 1;
    d = -simplex_[0];
    for (int iteration = 0; iteration < 64; ++iteration) {
      if (d.squaredNorm() < kTiny) return true;  // origin on the simplex
      const Eigen::Vector3d p = MinkowskiSupport(d);
      if (p.dot(d) < 0.0) return false;  // a separating direction
      simplex_[n_++] = p;
      if (DoSimplex(d)) return true;
    }
    return true;  // not converged: the shapes are touching to within rounding
  }

 private:
  static constexpr double kTiny = 1e-24;

  Eigen::Vector3d MinkowskiSupport(const Eigen::Vector3d& d) const { return Support(a_, d) - Support(b_, -d); }

  static Eigen::Vector3d TowardOriginFromLine(const Eigen::Vector3d& ab, const Eigen::Vector3d& ao) {
    return ab.cross(ao).cross(ab);
  }

  // Simplex [b, a]; a newest.
  bool Line(Eigen::Vector3d& d) {
    const Eigen::Vector3d a = simplex_[1];
    const Eigen::Vector3d ab = simplex_[0] - a;
    const Eigen::Vector3d ao = -a;
    if (ab.dot(ao) > 0.0) {
      d = TowardOriginFromLine(ab, ao);
      return d.squaredNorm() < kTiny * std::max(1.0, ab.squaredNorm());
    }
    simplex_[0] = a;
    n_ = 1;
    d = ao;
    return false;
  }

  // Simplex [c, b, a]; a newest.
  bool Triangle(Eigen::Vector3d& d) {
    const Eigen::Vector3d a = simplex_[2];
    const Eigen::Vector3d b = simplex_[1];
    const Eigen::Vector3d c = simplex_[0];
    const Eigen::Vector3d ab = b - a;
    const Eigen::Vector3d ac = c - a;
    const Eigen::Vector3d ao = -a;
    const Eigen::Vector3d abc = ab.cross(ac);
    if (abc.cross(ac).dot(ao) > 0.0) {
      if (ac.dot(ao) > 0.0) {
        simplex_[0] = c;
        simplex_[1] = a;
        n_ = 2;
        d = TowardOriginFromLine(ac, ao);
        return d.squaredNorm() < kTiny * std::max(1.0, ac.squaredNorm());
      }
      return StarAb(a, b, d);
    }
    if (ab.cross(abc).dot(ao) > 0.0) return StarAb(a, b, d);
    const double side = abc.dot(ao);
    if (side > 0.0) {
      d = abc;
    } else if (side < 0.0) {
      simplex_[0] = b;
      simplex_[1] = c;
      d = -abc;
    } else {
      return true;  // origin inside the triangle
    }
    return false;
  }

  bool StarAb(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& d) {
    simplex_[0] = b;
    simplex_[1] = a;
    n_ = 2;
    return Line(d);
  }

  // Simplex [d, c, b, a]; a newest; face normals below point out of the tetrahedron.
  bool Tetrahedron(Eigen::Vector3d& dir) {
    const Eigen::Vector3d a = simplex_[3];
    const Eigen::Vector3d b = simplex_[2];
    const Eigen::Vector3d c = simplex_[1];
    const Eigen::Vector3d d = simplex_[0];
    const Eigen::Vector3d ab = b - a;
    const Eigen::Vector3d ac = c - a;
    const Eigen::Vector3d ad = d - a;
    const Eigen::Vector3d ao = -a;
    if (ab.cross(ac).dot(ao) > 0.0) return Reduce(c, b, a, dir);
    if (ac.cross(ad).dot(ao) > 0.0) return Reduce(d, c, a, dir);
    if (ad.cross(ab).dot(ao) > 0.0) return Reduce(b, d, a, dir);
    return true;
  }

  bool Reduce(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, Eigen::Vector3d& d) {
    simplex_[0] = p0;
    simplex_[1] = p1;
    simplex_[2] = p2;
    n_ = 3;
    return Triangle(d);
  }

  bool DoSimplex(Eigen::Vector3d& d) {
    switch (n_) {
      case 2:
        return Line(d);
      case 3:
        return Triangle(d);
      case 4:
        return Tetrahedron(d);
      default:
        NEXTVIEW_EST_CHECK(false, "GJK simplex size out of range");
    }
    return false;
  }

  const Placed& a_;
  const Placed& b_;
  std::array<Eigen::Vector3d, 4> simplex_;
  int n_{0};
};

// Mixture prepared for repeated sampling: Cholesky factors computed once.
class MixtureSampler {
 public:
  explicit MixtureSampler(const GaussianMixture& mixture) : mixture_(mixture) {
    for (const MixtureComponent& c : mixture.components) {
      const Eigen::LLT<Matrix6d> llt(c.gaussian.covariance);
      NEXTVIEW_EST_CHECK(llt.info() == Eigen::Success, "covariance is not positive definite");
      factors_.push_back(llt.matrixL());
      total_ += c.weight;
    }
  }

  // Returns the component index; writes the pose.
  std::size_t Draw(std::mt19937_64& rng, Vector6d& pose) const {
    const std::size_t k = PickComponent(mixture_, total_, rng);
    std::normal_distribution<double> normal(0.0, 1.0);
    Vector6d z;
    for (int i = 0; i < 6; ++i) z(i) = normal(rng);
    pose = mixture_.components[k].gaussian.mean + factors_[k] * z;
    return k;
  }

 private:
  const GaussianMixture& mixture_;
  std::vector<Matrix6d> factors_;
  double total_{0.0};
};

const ObjectShape& ShapeOrThrow(const ShapeLookup& shapes, ClassId class_id) {
  const ObjectShape* shape = shapes ? shapes(class_id) : nullptr;
  if (shape == nullptr) {
    throw InvalidInput(InvalidInputKind::kUnknownClass, "no shape for class " + std::to_string(class_id));
  }
  return *shape;
}

}  // namespace

ObjectShape ObjectShape::Box(const Eigen::Vector3d& half_extents_m, const Symmetry& symmetry) {
  ObjectShape s;
  s.kind = Kind::kBox;
  s.half_extents_m = half_extents_m;
  s.symmetry = symmetry;
  return s;
}

ObjectShape ObjectShape::Cylinder(double radius_m, double height_m, const Symmetry& symmetry) {
  ObjectShape s;
  s.kind = Kind::kCylinder;
  s.radius_m = radius_m;
  s.height_m = height_m;
  s.symmetry = symmetry;
  return s;
}

double ObjectShape::BoundingRadius() const {
  return kind == Kind::kBox ? half_extents_m.norm() : std::hypot(radius_m, 0.5 * height_m);
}

void Validate(const ObjectShape& shape) {
  const bool finite =
      shape.half_extents_m.allFinite() && std::isfinite(shape.radius_m) && std::isfinite(shape.height_m);
  if (!finite) throw InvalidInput(InvalidInputKind::kNonFinite, "object shape has a NaN or infinite size");
  const bool positive = shape.kind == ObjectShape::Kind::kBox ? shape.half_extents_m.minCoeff() > 0.0
                                                              : shape.radius_m > 0.0 && shape.height_m > 0.0;
  if (!positive) throw InvalidInput(InvalidInputKind::kInvalidArgument, "object shape has a non-positive size");
  if (shape.symmetry.kind == Symmetry::Kind::kDiscreteZ && (shape.symmetry.order < 2 || shape.symmetry.order > 360)) {
    throw InvalidInput(InvalidInputKind::kInvalidArgument, "object symmetry order is outside [2, 360]");
  }
}

Symmetry SymmetryOf(const ShapeLookup& shapes, ClassId class_id) {
  if (!shapes) return Symmetry::None();
  return ShapeOrThrow(shapes, class_id).symmetry;
}

bool ShapesIntersect(const ObjectShape& a, const Vector6d& X_world_a, const ObjectShape& b, const Vector6d& X_world_b,
                     double shrink_m) {
  const Placed pa = Place(a, X_world_a, shrink_m);
  const Placed pb = Place(b, X_world_b, shrink_m);
  return Gjk(pa, pb).Intersect();
}

double IntersectionProbability(const GaussianMixture& a, const GaussianMixture& b, const ShapeLookup& shapes,
                               int samples, double shrink_m, std::mt19937_64& rng) {
  if (samples <= 0) return 0.0;
  std::vector<const ObjectShape*> shapes_a;
  std::vector<const ObjectShape*> shapes_b;
  for (const MixtureComponent& c : a.components) shapes_a.push_back(&ShapeOrThrow(shapes, c.class_id));
  for (const MixtureComponent& c : b.components) shapes_b.push_back(&ShapeOrThrow(shapes, c.class_id));
  // Cheap reach test first: most pairs in a scene are far apart.
  bool reachable = false;
  for (std::size_t i = 0; i < a.components.size() && !reachable; ++i) {
    const Gaussian6& ga = a.components[i].gaussian;
    for (std::size_t j = 0; j < b.components.size() && !reachable; ++j) {
      const Gaussian6& gb = b.components[j].gaussian;
      const double sigma = std::sqrt(ga.covariance.topLeftCorner<3, 3>().trace()) +
                           std::sqrt(gb.covariance.topLeftCorner<3, 3>().trace());
      const double reach = shapes_a[i]->BoundingRadius() + shapes_b[j]->BoundingRadius() + 5.0 * sigma;
      reachable = (ga.mean.head<3>() - gb.mean.head<3>()).norm() < reach;
    }
  }
  if (!reachable) return 0.0;
  const MixtureSampler sampler_a(a);
  const MixtureSampler sampler_b(b);
  int hits = 0;
  Vector6d pose_a;
  Vector6d pose_b;
  for (int s = 0; s < samples; ++s) {
    const std::size_t ka = sampler_a.Draw(rng, pose_a);
    const std::size_t kb = sampler_b.Draw(rng, pose_b);
    if (ShapesIntersect(*shapes_a[ka], pose_a, *shapes_b[kb], pose_b, shrink_m)) ++hits;
  }
  return static_cast<double>(hits) / samples;
}

}  // namespace nextview::estimation
