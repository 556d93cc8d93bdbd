#include "common/sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace nextview::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPaddingPx = 4;  // between atlas rectangles, so mipmaps do not bleed at once

int Px(double length_m, double px_per_m) { return std::max(8, static_cast<int>(std::lround(length_m * px_per_m))); }

struct BoxFaceFrame {
  Eigen::Vector3d centre, u, v, normal;  // p = centre + (s - 0.5) u + (t - 0.5) v
};

BoxFaceFrame BoxFace(const Eigen::Vector3d& h, int face) {
  const double a = h.x(), b = h.y(), c = h.z();
  switch (face) {
    case 0:
      return {{a, 0, 0}, {0, 2 * b, 0}, {0, 0, -2 * c}, {1, 0, 0}};  // px
    case 1:
      return {{-a, 0, 0}, {0, -2 * b, 0}, {0, 0, -2 * c}, {-1, 0, 0}};  // nx
    case 2:
      return {{0, b, 0}, {-2 * a, 0, 0}, {0, 0, -2 * c}, {0, 1, 0}};  // py
    case 3:
      return {{0, -b, 0}, {2 * a, 0, 0}, {0, 0, -2 * c}, {0, -1, 0}};  // ny
    case 4:
      return {{0, 0, c}, {2 * a, 0, 0}, {0, -2 * b, 0}, {0, 0, 1}};  // pz
    case 5:
      return {{0, 0, -c}, {2 * a, 0, 0}, {0, 2 * b, 0}, {0, 0, -1}};  // nz
    default:
      std::abort();
  }
}

/// Radius of the profile at height z, and the outward normal of its segment there.
void ProfileAt(const std::vector<Eigen::Vector2d>& profile, double z, double* r, Eigen::Vector2d* n_rz) {
  std::size_t i = 0;
  while (i + 2 < profile.size() && z > profile[i + 1].y()) ++i;
  const Eigen::Vector2d& p0 = profile[i];
  const Eigen::Vector2d& p1 = profile[i + 1];
  const double dz = p1.y() - p0.y();
  const double f = dz > 0 ? std::clamp((z - p0.y()) / dz, 0.0, 1.0) : 0.0;
  *r = p0.x() + f * (p1.x() - p0.x());
  *n_rz = Eigen::Vector2d(dz, -(p1.x() - p0.x())).normalized();
}

class MeshBuilder {
 public:
  MeshBuilder(const ObjectClass& c, Mesh& mesh) : c_(c), mesh_(mesh) {}
  /// Adds a vertex for the point (s, t) of `face`, at position p with normal n.
  std::uint32_t Vertex(int face, double s, double t, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const Face& f = c_.faces[static_cast<std::size_t>(face)];
    const double u = (f.x_px + s * f.width_px) / c_.texture_width_px;
    const double v = (f.y_px + t * f.height_px) / c_.texture_height_px;
    const float values[Mesh::kFloatsPerVertex] = {
        static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), static_cast<float>(n.x()),
        static_cast<float>(n.y()), static_cast<float>(n.z()), static_cast<float>(u),     static_cast<float>(v)};
    mesh_.vertices.insert(mesh_.vertices.end(), values, values + Mesh::kFloatsPerVertex);
    return static_cast<std::uint32_t>(mesh_.vertices.size() / Mesh::kFloatsPerVertex - 1);
  }
  /// Adds a triangle, ordered counter-clockwise about `outward`.
  void Triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, const Eigen::Vector3d& outward) {
    const Eigen::Vector3d pa = Position(a), pb = Position(b), pc = Position(c);
    if ((pb - pa).cross(pc - pa).dot(outward) < 0) std::swap(b, c);
    mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
  }

 private:
  Eigen::Vector3d Position(std::uint32_t i) const {
    const float* v = &mesh_.vertices[i * Mesh::kFloatsPerVertex];
    return {v[0], v[1], v[2]};
  }
  const ObjectClass& c_;
  Mesh& mesh_;
};

}  // namespace

void LayOutAtlas(ObjectClass& c) {
  c.faces.clear();
  const double ppm = c.px_per_m;
  int width = 0, height = 0;
  const auto place_row = [&](const std::vector<std::tuple<const char*, int, int>>& row) {
    int x = kPaddingPx, row_height = 0;
    for (const auto& [name, w, h] : row) {
      c.faces.push_back({name, x, height + kPaddingPx, w, h});
      x += w + kPaddingPx;
      row_height = std::max(row_height, h);
    }
    width = std::max(width, x);
    height += row_height + kPaddingPx;
  };
  if (c.kind == ShapeKind::kBox) {
    const Eigen::Vector3d size = 2.0 * c.shape.half_extents_m;
    const int X = Px(size.x(), ppm), Y = Px(size.y(), ppm), Z = Px(size.z(), ppm);
    place_row({{"px", Y, Z}, {"py", X, Z}, {"nx", Y, Z}, {"ny", X, Z}});
    place_row({{"pz", X, Y}, {"nz", X, Y}});
    // Faces in the order of BoxFace's index.
    std::vector<Face> ordered(6);
    for (const Face& f : c.faces) {
      static const char* kNames[] = {"px", "nx", "py", "ny", "pz", "nz"};
      for (int i = 0; i < 6; ++i)
        if (f.name == kNames[i]) ordered[static_cast<std::size_t>(i)] = f;
    }
    c.faces = ordered;
  } else {
    double r_max = 0;
    for (const auto& p : c.profile_m) r_max = std::max(r_max, p.x());
    const double h = c.profile_m.back().y() - c.profile_m.front().y();
    int side_w = Px(2 * kPi * r_max, ppm);
    // An n-fold symmetric print repeats a tile n times, so the width must divide by n.
    if (c.shape.symmetry.kind == estimation::Symmetry::Kind::kDiscreteZ)
      side_w = std::max(1, side_w / c.shape.symmetry.order) * c.shape.symmetry.order;
    place_row({{"side", side_w, Px(h, ppm)}});
    place_row({{"top", Px(2 * c.profile_m.back().x(), ppm), Px(2 * c.profile_m.back().x(), ppm)},
               {"bottom", Px(2 * c.profile_m.front().x(), ppm), Px(2 * c.profile_m.front().x(), ppm)}});
  }
  c.texture_width_px = width;
  c.texture_height_px = height;
}

std::optional<SurfacePoint> FaceToSurface(const ObjectClass& c, int face, double s, double t) {
  if (c.kind == ShapeKind::kBox) {
    const BoxFaceFrame f = BoxFace(c.shape.half_extents_m, face);
    return SurfacePoint{f.centre + (s - 0.5) * f.u + (t - 0.5) * f.v, f.normal};
  }
  const auto& profile = c.profile_m;
  if (face == 0) {
    const double z_top = profile.back().y(), z_bottom = profile.front().y();
    const double z = z_top - t * (z_top - z_bottom);
    const double phi = 2 * kPi * s;
    double r = 0;
    Eigen::Vector2d n_rz;
    ProfileAt(profile, z, &r, &n_rz);
    return SurfacePoint{{r * std::cos(phi), r * std::sin(phi), z},
                        {n_rz.x() * std::cos(phi), n_rz.x() * std::sin(phi), n_rz.y()}};
  }
  const bool top = face == 1;
  const double r = top ? profile.back().x() : profile.front().x();
  const double x = (s - 0.5) * 2 * r;
  const double y = (top ? -1.0 : 1.0) * (t - 0.5) * 2 * r;
  if (x * x + y * y > r * r) return std::nullopt;
  return SurfacePoint{{x, y, top ? profile.back().y() : profile.front().y()}, {0, 0, top ? 1.0 : -1.0}};
}

Mesh BuildMesh(const ObjectClass& c, int segments) {
  Mesh mesh;
  MeshBuilder b(c, mesh);
  if (c.kind == ShapeKind::kBox) {
    for (int face = 0; face < 6; ++face) {
      const BoxFaceFrame f = BoxFace(c.shape.half_extents_m, face);
      std::uint32_t v[4];
      for (int k = 0; k < 4; ++k) {
        const double s = (k == 1 || k == 2) ? 1.0 : 0.0, t = k >= 2 ? 1.0 : 0.0;
        v[k] = b.Vertex(face, s, t, f.centre + (s - 0.5) * f.u + (t - 0.5) * f.v, f.normal);
      }
      b.Triangle(v[0], v[1], v[2], f.normal);
      b.Triangle(v[0], v[2], v[3], f.normal);
    }
    return mesh;
  }
  const auto& profile = c.profile_m;
  const double z_top = profile.back().y(), z_bottom = profile.front().y();
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Eigen::Vector2d p0 = profile[i], p1 = profile[i + 1];
    const Eigen::Vector2d n_rz = Eigen::Vector2d(p1.y() - p0.y(), -(p1.x() - p0.x())).normalized();
    const double t0 = (z_top - p0.y()) / (z_top - z_bottom), t1 = (z_top - p1.y()) / (z_top - z_bottom);
    std::vector<std::uint32_t> lower, upper;
    for (int k = 0; k <= segments; ++k) {
      const double s = static_cast<double>(k) / segments, phi = 2 * kPi * s;
      const Eigen::Vector3d n(n_rz.x() * std::cos(phi), n_rz.x() * std::sin(phi), n_rz.y());
      lower.push_back(b.Vertex(0, s, t0, {p0.x() * std::cos(phi), p0.x() * std::sin(phi), p0.y()}, n));
      upper.push_back(b.Vertex(0, s, t1, {p1.x() * std::cos(phi), p1.x() * std::sin(phi), p1.y()}, n));
    }
    for (int k = 0; k < segments; ++k) {
      const double phi = 2 * kPi * (k + 0.5) / segments;
      const Eigen::Vector3d n(n_rz.x() * std::cos(phi), n_rz.x() * std::sin(phi), n_rz.y());
      const auto kk = static_cast<std::size_t>(k);
      if (p0.x() > 0) b.Triangle(lower[kk], lower[kk + 1], upper[kk + 1], n);
      if (p1.x() > 0) b.Triangle(lower[kk], upper[kk + 1], upper[kk], n);
    }
  }
  for (int cap = 1; cap <= 2; ++cap) {
    const bool top = cap == 1;
    const double r = top ? profile.back().x() : profile.front().x();
    const double z = top ? z_top : z_bottom;
    if (r <= 0) continue;
    const Eigen::Vector3d n(0, 0, top ? 1.0 : -1.0);
    const auto st = [&](double x, double y) {
      return Eigen::Vector2d(x / (2 * r) + 0.5, (top ? -y : y) / (2 * r) + 0.5);
    };
    const std::uint32_t centre = b.Vertex(cap, 0.5, 0.5, {0, 0, z}, n);
    std::vector<std::uint32_t> rim;
    for (int k = 0; k <= segments; ++k) {
      const double phi = 2 * kPi * k / segments;
      const double x = r * std::cos(phi), y = r * std::sin(phi);
      const Eigen::Vector2d uv = st(x, y);
      rim.push_back(b.Vertex(cap, uv.x(), uv.y(), {x, y, z}, n));
    }
    for (std::size_t k = 0; k + 1 < rim.size(); ++k) b.Triangle(centre, rim[k], rim[k + 1], n);
  }
  return mesh;
}

}  // namespace nextview::sim
