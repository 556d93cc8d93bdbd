#pragma once
/// @file
/// Scenes on the table: the YAML scene format (common/sim/README.md), its
/// checks (known classes, no two objects intersecting, nothing below the table top), a
/// seeded generator of non-intersecting scenes with stacking, and the reference scene
/// kitchen-fig4 after the paper's Fig. 4a.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/sim/database.hpp"

namespace nextview::sim {

/// A scene file that cannot be used; the message starts with "file:line: ".
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& source, int line, const std::string& message);
  [[nodiscard]] int line() const { return line_; }

 private:
  int line_;
};

struct SceneObject {
  std::string class_name;
  ClassId class_id{0};
  Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
  /// Line of the object's entry in its scene file (1-based); 0 when generated.
  int source_line{0};
};

/// Objects on a table whose top is the world's z = 0 plane, centred at the origin.
/// Instance ids in rendered images are index + 1 (see renderer.hpp).
struct Scene {
  std::string name;
  double table_size_x_m{1.2};
  double table_size_y_m{0.8};
  std::vector<SceneObject> objects;
};

/// Parses scene YAML; `source` names the text in errors (a file name).
/// @throws SceneError (with the line) for malformed YAML, unknown keys or classes, bad
/// values, and objects that intersect each other or the table.
Scene ParseScene(const std::string& yaml_text, const std::string& source, const ObjectDatabase& db);
/// ParseScene on a file's contents. @throws SceneError naming the file.
Scene LoadScene(const std::filesystem::path& path, const ObjectDatabase& db);
/// Scene YAML that ParseScene reads back (poses as position_m + rotation_vector).
std::string SceneToYaml(const Scene& scene);

/// One thing wrong with a scene.
struct SceneProblem {
  int object{-1};       ///< index of the object at fault
  int other{-1};        ///< index of the object it intersects, or -1
  std::string message;  ///< e.g. "object 3 (jam_tin_strawberry) intersects object 1 (salt_box)"
};

/// Intersections (shapes shrunk by `tolerance_m`, so resting contact is allowed), objects
/// reaching below the table top by more than `tolerance_m`, and centres off the table.
/// Bottles count as their bounding cylinders. @pre every class is in `db`.
std::vector<SceneProblem> CheckScene(const Scene& scene, const ObjectDatabase& db, double tolerance_m = 0.001);

/// Random scenes: classes drawn uniformly, resting poses (upright, boxes sometimes on a
/// side), random yaw, some objects stacked on boxes; rejection sampling keeps them apart.
struct SceneGeneratorConfig {
  int object_count{6};
  double table_size_x_m{1.2};
  double table_size_y_m{0.8};
  /// Objects are placed within this radius of the table centre (where every viewpoint looks).
  double placement_radius_m{0.35};
  /// Probability that an object is put on top of a box already placed.
  double stack_probability{0.25};
  /// Probability that a box rests on a side face instead of its bottom.
  double lying_probability{0.3};
  int max_attempts_per_object{500};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("object_count", object_count, "objects per scene", Range<int>{0, 100});
    v("table_size_x_m", table_size_x_m, "table length (m)", Range<double>{0.2, 10.0});
    v("table_size_y_m", table_size_y_m, "table width (m)", Range<double>{0.2, 10.0});
    v("placement_radius_m", placement_radius_m, "objects lie within this radius of the centre (m)",
      Range<double>{0.05, 10.0});
    v("stack_probability", stack_probability, "probability of stacking an object on a box", Range<double>{0.0, 1.0});
    v("lying_probability", lying_probability, "probability of a box lying on a side", Range<double>{0.0, 1.0});
    v("max_attempts_per_object", max_attempts_per_object, "placement tries before giving up", Range<int>{1, 100000});
  }
};

/// @param classes names to draw from (empty: every class of `db`).
/// @throws std::runtime_error when the objects cannot be placed in the attempts allowed.
Scene GenerateScene(const ObjectDatabase& db, const SceneGeneratorConfig& config, std::uint64_t seed,
                    const std::vector<std::string>& classes = {});

/// Classes of kitchen-fig4 (a database for it must hold these).
std::vector<std::string> KitchenFig4ClassNames();
/// The reference scene: 11 objects of 9 classes after Fig. 4a.
/// @throws SceneError when `db` lacks one of its classes.
Scene KitchenFig4(const ObjectDatabase& db);
/// kitchen-fig4 in the scene format.
const std::string& KitchenFig4Yaml();

/// The scene a text names, as the camera's `scene` option and the evaluation's runs.csv spell
/// it: "kitchen-fig4", "random:<seed>:<n>" (GenerateScene, n objects, 0 to 100) or a scene
/// file. The scene's name is the text (a file's: its stem, unless the file names it).
/// @throws std::invalid_argument for a malformed random:<seed>:<n>; as KitchenFig4,
///   GenerateScene and LoadScene otherwise.
Scene SceneFromSpec(const std::string& text, const ObjectDatabase& db);

}  // namespace nextview::sim
