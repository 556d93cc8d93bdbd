#pragma once
/// @file
/// What scene_model/markers and /tf show, as plain geometry: per mixture component
/// the 97% ellipsoid of the translation, and, as in the paper's Fig. 5, the rotation axis
/// e = r/|r| drawn from the mean with the 97% ellipsoid of the rotation vector's covariance
/// at its tip (rad shown as metres times rotation_scale_m_per_rad); per object its frame and
/// the shape of its most probable class there. The node turns this into
/// visualization_msgs/MarkerArray and tf2_msgs/TFMessage.
///
/// The pose of an object (its tf frame, where its shape is drawn) is the mean of its
/// **dominant component** (the highest weight; the first of equals), not a mean over the
/// mixture: the mean of a rotation mixture is ill-defined (two modes of a box flipped end over
/// end average to a pose between them that neither supports, and rotation vectors near
/// theta = pi average across the boundary), while the dominant component is one pose the
/// belief holds, the one a grasp would use.

#include <Eigen/Geometry>
#include <functional>
#include <span>
#include <string>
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

// --- Object frames (/tf) ---

/// The dominant (highest-weight; the first of equals) component of a mixture.
/// @pre the mixture is not empty.
const estimation::MixtureComponent& DominantComponent(const estimation::GaussianMixture& mixture);

struct ObjectFrame {
  estimation::InstanceId instance_id{0};
  /// The dominant component's mean pose (object -> world).
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
};

/// tf child frame name of an instance: "object_<instance_id>".
std::string ObjectFrameName(estimation::InstanceId instance_id);

/// One frame per object hypothesis with components, in the scene's order.
std::vector<ObjectFrame> MakeObjectFrames(const estimation::Scene& scene);

// --- Object shapes ---

/// How a class is drawn, in its object frame (origin at the geometric centre, z along the
/// axis of cylinders and revolved shapes; common/sim/database.hpp).
struct ClassGeometry {
  enum class Kind { kBox, kCylinder, kRevolved };
  Kind kind{Kind::kBox};
  /// kBox: half sizes along x, y, z.
  Eigen::Vector3d half_extents_m{Eigen::Vector3d::Zero()};
  /// kCylinder.
  double radius_m{0.0};
  double height_m{0.0};
  /// kRevolved: the profile (radius, z) bottom to top, revolved about z (bottles, cups).
  std::vector<Eigen::Vector2d> profile_m;
};

/// class id -> geometry; nullptr for a class it does not know.
using ClassGeometryLookup = std::function<const ClassGeometry*(estimation::ClassId)>;

/// The catalogue's classes (sim::CatalogueClasses: boxes, cylinders, and bottles and cups as
/// revolved profiles), built once; safe to call from any thread.
ClassGeometryLookup CatalogueGeometry();

/// A closed triangle mesh of `profile_m` (radius, z; bottom to top, z increasing) revolved
/// about z in `segments` steps: 3 vertices per triangle, counter-clockwise seen from outside
/// (outward normals), the bottom and top closed by discs where their radius is above zero.
/// Triangles: 2 * segments per profile segment (one where an end has radius 0) plus segments
/// per disc; for the catalogue's bottles (5 points, 24 segments) 240.
/// @pre profile_m.size() >= 2, segments >= 3.
std::vector<Eigen::Vector3d> RevolvedProfileMesh(std::span<const Eigen::Vector2d> profile_m, int segments);

struct ShapeGlyph {
  estimation::InstanceId instance_id{0};
  /// The most probable class (the shape drawn) and its probability.
  estimation::ClassId class_id{0};
  double probability{0.0};
  ClassGeometry::Kind kind{ClassGeometry::Kind::kBox};
  /// The object's frame (MakeObjectFrames).
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
  /// CUBE: the full extents; CYLINDER: (2 r, 2 r, h); revolved: (1, 1, 1) (a mesh's scale).
  Eigen::Vector3d scale_m{Eigen::Vector3d::Ones()};
  /// kRevolved: RevolvedProfileMesh in the object frame.
  std::vector<Eigen::Vector3d> triangles_object_m;
};

/// Per object hypothesis the shape of its most probable class at its dominant component's
/// mean. Objects whose class `geometry` does not know are left out.
std::vector<ShapeGlyph> MakeShapeGlyphs(const estimation::Scene& scene, const ClassGeometryLookup& geometry,
                                        int mesh_segments = 24);

struct Rgb {
  double r{0}, g{0}, b{0};
};
/// Colour number `index` of a sequence whose hues step by the golden ratio (hue = frac(index *
/// 0.618...)), so neighbouring indices are far apart; full saturation lightened to 0.2..1.
Rgb GoldenRatioColour(double index);
/// A stable colour per class id: GoldenRatioColour(class_id + 0.5) (half a step off the
/// instances' colours, which the ellipsoids use). The same id, the same colour, in every run.
Rgb ClassColour(estimation::ClassId class_id);
/// Opacity of a shape from its class probability: the probability, never below 0.3 (an
/// uncertain object stays visible).
double ShapeAlpha(double probability);

}  // namespace nextview::scene_model
