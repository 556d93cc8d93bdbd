#pragma once
/// @file
/// Object geometry for geometry-based data association (paper V.A): boxes and cylinders
/// with the object frame at the geometric centre (cylinders: z along the axis), and an
/// intersection test between two placed shapes (GJK on the shapes' support functions).

#include <functional>
#include <random>

#include "common/estimation/gaussian.hpp"
#include "common/estimation/pose.hpp"

namespace nextview::estimation {

/// Shape of one object class, as the object database provides it.
struct ObjectShape {
  enum class Kind { kBox, kCylinder };
  Kind kind{Kind::kBox};
  /// Box only: half sizes along the object x, y, z axes.
  Eigen::Vector3d half_extents_m{Eigen::Vector3d::Zero()};
  /// Cylinder only.
  double radius_m{0.0};
  double height_m{0.0};
  /// Appearance symmetry about the object z axis (a labelled can is not symmetric even
  /// though its shape is); used by the symmetry-aware alignment and distance.
  Symmetry symmetry;

  static ObjectShape Box(const Eigen::Vector3d& half_extents_m, const Symmetry& symmetry = Symmetry::None());
  static ObjectShape Cylinder(double radius_m, double height_m, const Symmetry& symmetry = Symmetry::None());
  /// Radius of the smallest sphere about the origin that holds the shape.
  [[nodiscard]] double BoundingRadius() const;
};

/// @throws InvalidInput (kInvalidArgument / kNonFinite) for non-positive or non-finite sizes.
void Validate(const ObjectShape& shape);

/// class id -> shape; returns nullptr for a class it does not know. Decouples association
/// from the object database. Must be callable concurrently if the caller runs updates in
/// parallel (it is only read).
using ShapeLookup = std::function<const ObjectShape*(ClassId)>;

/// Symmetry of a class through the lookup; Symmetry::None() when `shapes` is empty.
/// @throws InvalidInput (kUnknownClass) when the lookup does not know the class.
Symmetry SymmetryOf(const ShapeLookup& shapes, ClassId class_id);

/// True when the two shapes at the given poses overlap after each was shrunk by
/// `shrink_m` on every side (shrinking is clamped so a shape never vanishes).
bool ShapesIntersect(const ObjectShape& a, const Vector6d& X_world_a, const ObjectShape& b, const Vector6d& X_world_b,
                     double shrink_m = 0.0);

/// Fraction of `samples` joint draws (class and pose from each mixture) for which the two
/// objects' shapes intersect. Returns 0 without sampling when no pair of components can
/// come within reach (centres further apart than bounding radii plus 5 sigma).
/// @throws InvalidInput (kUnknownClass) when a class has no shape.
double IntersectionProbability(const GaussianMixture& a, const GaussianMixture& b, const ShapeLookup& shapes,
                               int samples, double shrink_m, std::mt19937_64& rng);

}  // namespace nextview::estimation
