#pragma once
/// @file
/// The object database: household item classes at real sizes, each with a
/// printed texture atlas generated from a seed and a feature model (SIFT keypoints of every
/// face mapped to 3D points and normals on the object surface, paper V.B). Built once by
/// BuildDatabase() into a directory (YAML + PNG + binary features, see common/sim/README.md)
/// and cached there by a key over everything the build depends on.
///
/// Object frame: origin at the shape's geometric centre, z along a cylinder's or bottle's
/// symmetry axis (the convention of common/estimation/geometry.hpp, whose ObjectShape each
/// class carries for association and intersection tests).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/estimation/geometry.hpp"
#include "common/sim/image.hpp"

namespace nextview::sim {

using estimation::ClassId;

/// A database directory that is missing, malformed or inconsistent; names the file (and the
/// line where there is one).
class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How the surface of a class is built. kBottle is a surface of revolution about z with a
/// piecewise-linear profile (bottles, cups); its ObjectShape is the bounding cylinder.
enum class ShapeKind { kBox, kCylinder, kBottle };

/// One rectangle of the texture atlas and the surface it is printed on. Box faces are
/// named px, nx, py, ny, pz, nz (outward normal +x, -x, ...); revolved shapes have side,
/// top, bottom. The mapping of a rectangle to the surface is fixed per name (README).
struct Face {
  std::string name;
  int x_px{0}, y_px{0}, width_px{0}, height_px{0};
};

/// One feature of the model: a SIFT keypoint on a face and where it lies on the object.
struct Feature {
  std::uint16_t face{0};                ///< index into ObjectClass::faces
  float u_px{0}, v_px{0};               ///< keypoint in atlas pixels
  Eigen::Vector3f p_object_m{0, 0, 0};  ///< 3D point on the surface, object frame
  Eigen::Vector3f n_object{0, 0, 1};    ///< outward unit normal there
  float size_px{0};                     ///< SIFT diameter in atlas pixels (size_px / px_per_m = metres)
  float angle_deg{0};                   ///< SIFT orientation in the atlas image
  float response{0};
  std::int32_t octave{0};                      ///< as OpenCV packs it
  std::array<std::uint8_t, 128> descriptor{};  ///< OpenCV SIFT descriptor (integer-valued 0..255)
};

/// One class of the database.
struct ObjectClass {
  ClassId id{0};       ///< 1..N, stable: the class's position in the catalogue
  std::string name;    ///< e.g. "soup_box_green"
  std::string family;  ///< look-alike family (same print, other colour); empty when none
  std::string colour;  ///< colour name of the print
  ShapeKind kind{ShapeKind::kBox};
  /// For association and intersection tests (bottles: the bounding cylinder); also carries
  /// the appearance symmetry about z.
  estimation::ObjectShape shape;
  /// kCylinder / kBottle: (radius, z) in metres, bottom to top, object frame.
  std::vector<Eigen::Vector2d> profile_m;
  double px_per_m{0};  ///< print resolution of the atlas
  int texture_width_px{0}, texture_height_px{0};
  std::vector<Face> faces;
  std::string texture_file;   ///< relative to the database directory
  std::string features_file;  ///< relative to the database directory
  std::vector<Feature> features;

  /// Height of the shape along its own z axis.
  [[nodiscard]] double HeightM() const;
};

/// What to build. The default is the full 100-class database.
struct DatabaseOptions {
  /// Names of catalogue classes to build (ids stay those of the full catalogue); empty: all.
  std::vector<std::string> only_classes;
  /// Print resolution of the texture atlases (pixels per metre).
  double px_per_m{1000.0};
  /// At most this many SIFT features per face, strongest first (0: no limit).
  int max_features_per_face{400};
  /// Worker threads (0: hardware concurrency). The output does not depend on it.
  int threads{0};
};

/// A loaded database. Immutable after loading; safe to read from several threads.
class ObjectDatabase {
 public:
  /// Loads `dir/database.yaml` and every class's features (textures stay on disk).
  /// @throws DatabaseError naming the file.
  static ObjectDatabase Load(const std::filesystem::path& dir);

  [[nodiscard]] const std::vector<ObjectClass>& classes() const { return classes_; }
  /// nullptr when unknown.
  [[nodiscard]] const ObjectClass* Find(std::string_view name) const;
  [[nodiscard]] const ObjectClass* Find(ClassId id) const;
  /// @throws DatabaseError when unknown.
  [[nodiscard]] const ObjectClass& Get(std::string_view name) const;
  /// Reads a class's texture atlas (RGB). @throws DatabaseError when the PNG cannot be read.
  [[nodiscard]] ImageU8 LoadTexture(const ObjectClass& object_class) const;
  /// class id -> shape, for estimation's association (valid while this database lives).
  [[nodiscard]] estimation::ShapeLookup Shapes() const;

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  /// Hash of every file of the database: equal hashes, equal databases.
  [[nodiscard]] std::uint64_t content_hash() const { return content_hash_; }

 private:
  std::filesystem::path dir_;
  std::uint64_t seed_{0};
  std::uint64_t content_hash_{0};
  std::vector<ObjectClass> classes_;
};

/// Builds the database for `seed` into `dir` (created if needed), or, when `dir` already
/// holds a complete build with the same key (seed, options, generator version) whose files
/// still have their recorded hashes, just loads it. Deterministic: the same seed and
/// options give byte-identical files whatever the thread count.
/// @param was_cached set to whether the cache was used.
/// @throws DatabaseError for an unknown class name or an unwritable directory.
ObjectDatabase BuildDatabase(std::uint64_t seed, const std::filesystem::path& dir, const DatabaseOptions& options = {},
                             bool* was_cached = nullptr);

/// Where the database is cached unless told otherwise: $XDG_CACHE_HOME/nextview/db, else
/// ~/.cache/nextview/db, else out/db.
std::filesystem::path DefaultDatabaseDir();

/// The seed of the default database (every component builds the same one from it).
inline constexpr std::uint64_t kDefaultDatabaseSeed = 2010;

/// The database already built in `dir` for this seed and these options, if it is there
/// complete and intact; nullopt otherwise. Never builds.
std::optional<ObjectDatabase> LoadCachedDatabase(std::uint64_t seed, const std::filesystem::path& dir,
                                                 const DatabaseOptions& options = {});

/// Names of every class of the catalogue, in id order (id = index + 1).
std::vector<std::string> CatalogueClassNames();
/// Every class of the catalogue as it would be built (shape, layout, family, symmetry),
/// without textures or features; cheap.
std::vector<ObjectClass> CatalogueClasses(double px_per_m = 1000.0);

/// Grey value a camera would see (ITU-R BT.601 weights, as OpenCV's RGB2GRAY).
inline std::uint8_t GreyOf(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return static_cast<std::uint8_t>((r * 4899 + g * 9617 + b * 1868 + 8192) >> 14);
}

}  // namespace nextview::sim
