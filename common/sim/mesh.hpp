#pragma once
/// @file
/// Surface geometry of a database class: the texture-atlas layout, the map from a point of a
/// face's print to the 3D surface (used for the feature model), and the triangle mesh the
/// renderer draws. Pure functions of the class description.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/sim/database.hpp"

namespace nextview::sim {

/// Triangles with interleaved vertices: position (3, object frame, m), outward normal (3),
/// atlas texture coordinates (2, in [0, 1], row 0 of the atlas at v = 0).
struct Mesh {
  static constexpr int kFloatsPerVertex = 8;
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;  ///< counter-clockwise seen from outside
};

/// A point on the surface with its outward normal, object frame.
struct SurfacePoint {
  Eigen::Vector3d p_object_m;
  Eigen::Vector3d n_object;
};

/// Fills faces, texture_width_px and texture_height_px from the shape and px_per_m.
void LayOutAtlas(ObjectClass& object_class);

/// Where the point (s, t) of face `face` (s right, t down, both in [0, 1] across the face's
/// rectangle) lies on the surface; nullopt outside the surface (a cap's corners).
std::optional<SurfacePoint> FaceToSurface(const ObjectClass& object_class, int face, double s, double t);

/// The class's triangle mesh; revolved shapes use `segments` around the axis.
Mesh BuildMesh(const ObjectClass& object_class, int segments = 64);

}  // namespace nextview::sim
