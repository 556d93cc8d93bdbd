#include "common/sim/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/estimation/pose.hpp"
#include "common/sim/mesh.hpp"
#include "common/sim/rng.hpp"

namespace nextview::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Describe(const Scene& s, int i) {
  return "object " + std::to_string(i + 1) + " (" + s.objects[static_cast<std::size_t>(i)].class_name + ")";
}

/// Lowest z of the class's surface at a pose (mesh vertices: exact for boxes, to the
/// polygon approximation for revolved shapes).
double LowestZ(const Mesh& mesh, const Eigen::Isometry3d& X) {
  double z = 1e300;
  for (std::size_t i = 0; i < mesh.vertices.size(); i += Mesh::kFloatsPerVertex) {
    const Eigen::Vector3d p(mesh.vertices[i], mesh.vertices[i + 1], mesh.vertices[i + 2]);
    z = std::min(z, (X * p).z());
  }
  return z;
}

std::vector<double> ReadVector(const YAML::Node& node, std::size_t size, const std::string& source, const char* key) {
  std::vector<double> v;
  try {
    v = node.as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    throw SceneError(source, node.Mark().line + 1,
                     std::string("'") + key + "' must be a list of " + std::to_string(size) + " numbers");
  }
  if (v.size() != size)
    throw SceneError(source, node.Mark().line + 1,
                     std::string("'") + key + "' must have " + std::to_string(size) + " numbers");
  for (double x : v)
    if (!std::isfinite(x)) throw SceneError(source, node.Mark().line + 1, std::string("'") + key + "' is not finite");
  return v;
}

}  // namespace

SceneError::SceneError(const std::string& source, int line, const std::string& message)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + message), line_(line) {}

Scene ParseScene(const std::string& text, const std::string& source, const ObjectDatabase& db) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SceneError(source, e.mark.line + 1, "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw SceneError(source, root.Mark().line + 1, "a scene is a map with 'objects'");
  Scene scene;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const int line = entry.first.Mark().line + 1;
    if (key == "name") {
      scene.name = entry.second.as<std::string>();
    } else if (key == "table_size_m") {
      const auto v = ReadVector(entry.second, 2, source, "table_size_m");
      if (v[0] <= 0 || v[1] <= 0) throw SceneError(source, line, "table_size_m must be positive");
      scene.table_size_x_m = v[0];
      scene.table_size_y_m = v[1];
    } else if (key != "objects") {
      throw SceneError(source, line, "unknown key '" + key + "' (known: name, table_size_m, objects)");
    }
  }
  const YAML::Node objects = root["objects"];
  if (!objects || !objects.IsSequence()) throw SceneError(source, root.Mark().line + 1, "missing 'objects' list");
  for (const YAML::Node& n : objects) {
    const int line = n.Mark().line + 1;
    if (!n.IsMap()) throw SceneError(source, line, "an object is a map with 'class' and 'position_m'");
    SceneObject object;
    object.source_line = line;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d rotation_vector = Eigen::Vector3d::Zero();
    double yaw_rad = 0;
    bool has_class = false, has_position = false;
    for (const auto& entry : n) {
      const std::string key = entry.first.as<std::string>();
      const int key_line = entry.first.Mark().line + 1;
      if (key == "class") {
        object.class_name = entry.second.as<std::string>();
        const ObjectClass* c = db.Find(object.class_name);
        if (!c) throw SceneError(source, key_line, "unknown object class '" + object.class_name + "'");
        object.class_id = c->id;
        has_class = true;
      } else if (key == "position_m") {
        const auto v = ReadVector(entry.second, 3, source, "position_m");
        position = {v[0], v[1], v[2]};
        has_position = true;
      } else if (key == "rotation_vector") {
        const auto v = ReadVector(entry.second, 3, source, "rotation_vector");
        rotation_vector = {v[0], v[1], v[2]};
      } else if (key == "yaw_rad") {
        try {
          yaw_rad = entry.second.as<double>();
        } catch (const YAML::Exception&) {
          throw SceneError(source, key_line, "'yaw_rad' must be a number");
        }
      } else {
        throw SceneError(source, key_line,
                         "unknown key '" + key + "' (known: class, position_m, rotation_vector, yaw_rad)");
      }
    }
    if (!has_class) throw SceneError(source, line, "object without 'class'");
    if (!has_position) throw SceneError(source, line, "object without 'position_m'");
    // Orientation: first the rotation vector, then the yaw about the world's z axis.
    object.X_world_object.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                     estimation::RotationMatrixFromRotationVector(rotation_vector);
    object.X_world_object.translation() = position;
    scene.objects.push_back(object);
  }
  const auto problems = CheckScene(scene, db);
  if (!problems.empty()) {
    const SceneProblem& p = problems.front();
    throw SceneError(source, scene.objects[static_cast<std::size_t>(p.object)].source_line, p.message);
  }
  return scene;
}

Scene LoadScene(const std::filesystem::path& path, const ObjectDatabase& db) {
  std::ifstream in(path);
  if (!in) throw SceneError(path.string(), 0, "cannot read the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseScene(text.str(), path.string(), db);
}

std::string SceneToYaml(const Scene& scene) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  if (!scene.name.empty()) out << YAML::Key << "name" << YAML::Value << scene.name;
  out << YAML::Key << "table_size_m" << YAML::Value << YAML::Flow
      << std::vector<double>{scene.table_size_x_m, scene.table_size_y_m};
  out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const SceneObject& o : scene.objects) {
    const Eigen::Vector3d p = o.X_world_object.translation();
    const Eigen::Vector3d r = estimation::RotationVectorFromRotationMatrix(o.X_world_object.linear());
    out << YAML::BeginMap << YAML::Key << "class" << YAML::Value << o.class_name;
    out << YAML::Key << "position_m" << YAML::Value << YAML::Flow << std::vector<double>{p.x(), p.y(), p.z()};
    out << YAML::Key << "rotation_vector" << YAML::Value << YAML::Flow << std::vector<double>{r.x(), r.y(), r.z()};
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::vector<SceneProblem> CheckScene(const Scene& scene, const ObjectDatabase& db, double tolerance_m) {
  std::vector<SceneProblem> problems;
  std::map<ClassId, Mesh> meshes;
  const int n = static_cast<int>(scene.objects.size());
  for (int i = 0; i < n; ++i) {
    const SceneObject& o = scene.objects[static_cast<std::size_t>(i)];
    const ObjectClass* c = db.Find(o.class_id);
    if (!c) std::abort();  // @pre: the caller resolved the classes
    if (!meshes.count(c->id)) meshes.emplace(c->id, BuildMesh(*c, 32));
    const Eigen::Vector3d p = o.X_world_object.translation();
    if (std::abs(p.x()) > scene.table_size_x_m / 2 || std::abs(p.y()) > scene.table_size_y_m / 2)
      problems.push_back({i, -1, Describe(scene, i) + " is off the table"});
    const double lowest = LowestZ(meshes.at(c->id), o.X_world_object);
    if (lowest < -tolerance_m) {
      std::ostringstream m;
      m << Describe(scene, i) << " reaches " << -lowest * 1000 << " mm below the table top";
      problems.push_back({i, -1, m.str()});
    }
    for (int j = 0; j < i; ++j) {
      const SceneObject& other = scene.objects[static_cast<std::size_t>(j)];
      const ObjectClass* d = db.Find(other.class_id);
      if (estimation::ShapesIntersect(c->shape, estimation::PoseFromIsometry(o.X_world_object), d->shape,
                                      estimation::PoseFromIsometry(other.X_world_object), tolerance_m))
        problems.push_back({i, j, Describe(scene, i) + " intersects " + Describe(scene, j)});
    }
  }
  return problems;
}

Scene GenerateScene(const ObjectDatabase& db, const SceneGeneratorConfig& config, std::uint64_t seed,
                    const std::vector<std::string>& classes) {
  std::vector<const ObjectClass*> pool;
  if (classes.empty()) {
    for (const ObjectClass& c : db.classes()) pool.push_back(&c);
  } else {
    for (const std::string& name : classes) pool.push_back(&db.Get(name));
  }
  if (pool.empty()) throw std::runtime_error("GenerateScene: no classes to draw from");
  Rng rng(seed);
  Scene scene;
  scene.name = "generated-" + std::to_string(seed);
  scene.table_size_x_m = config.table_size_x_m;
  scene.table_size_y_m = config.table_size_y_m;
  struct Support {
    double top_z, half_x, half_y;  // top face height and half sizes in the support's yawed frame
  };
  std::vector<std::optional<Support>> supports;  // per placed object: a flat top to stack on
  std::vector<estimation::Vector6d> poses;
  for (int i = 0; i < config.object_count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < config.max_attempts_per_object && !placed; ++attempt) {
      const ObjectClass& c = *pool[static_cast<std::size_t>(rng.Int(static_cast<int>(pool.size())))];
      // Resting orientation: which object axis points up, and the half sizes around it.
      Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();
      double up_half = c.HeightM() / 2, foot_x = c.shape.BoundingRadius(), foot_y = foot_x;
      if (c.kind == ShapeKind::kBox) {
        const Eigen::Vector3d h = c.shape.half_extents_m;
        foot_x = h.x();
        foot_y = h.y();
        if (rng.Bernoulli(config.lying_probability)) {
          if (rng.Bernoulli(0.5)) {  // object x up
            R_rest = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
            up_half = h.x();
            foot_x = h.z();
          } else {  // object y up
            R_rest = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
            up_half = h.y();
            foot_y = h.z();
          }
        }
      } else {
        foot_x = foot_y = c.shape.radius_m;
      }
      double yaw = rng.Uniform(-kPi, kPi);
      Eigen::Vector3d position;
      std::vector<int> candidates;
      for (std::size_t k = 0; k < supports.size(); ++k)
        if (supports[k] && supports[k]->half_x >= 0.8 * foot_x && supports[k]->half_y >= 0.8 * foot_y)
          candidates.push_back(static_cast<int>(k));
      if (!candidates.empty() && rng.Bernoulli(config.stack_probability)) {
        const int k = candidates[static_cast<std::size_t>(rng.Int(static_cast<int>(candidates.size())))];
        const Support& s = *supports[static_cast<std::size_t>(k)];
        const Eigen::Isometry3d& X_support = scene.objects[static_cast<std::size_t>(k)].X_world_object;
        const double support_yaw = std::atan2(X_support.linear()(1, 0), X_support.linear()(0, 0));
        // Near the centre of the support's top, roughly aligned with it (stable).
        const Eigen::Vector2d offset(rng.Uniform(-0.25, 0.25) * s.half_x, rng.Uniform(-0.25, 0.25) * s.half_y);
        const Eigen::Vector2d xy = X_support.translation().head<2>() + Eigen::Rotation2Dd(support_yaw) * offset;
        position = {xy.x(), xy.y(), s.top_z + up_half};
        yaw = support_yaw + rng.Uniform(-0.3, 0.3) + (rng.Bernoulli(0.5) ? kPi : 0.0);
      } else {
        const double r = config.placement_radius_m * std::sqrt(rng.Uniform()), a = rng.Uniform(-kPi, kPi);
        position = {r * std::cos(a), r * std::sin(a), up_half};
        const double reach = std::hypot(foot_x, foot_y);
        if (std::abs(position.x()) + reach > config.table_size_x_m / 2 ||
            std::abs(position.y()) + reach > config.table_size_y_m / 2)
          continue;
      }
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_rest;
      X.translation() = position;
      const estimation::Vector6d pose = estimation::PoseFromIsometry(X);
      bool free = true;
      for (std::size_t k = 0; k < poses.size() && free; ++k)
        free = !estimation::ShapesIntersect(c.shape, pose, db.Find(scene.objects[k].class_id)->shape, poses[k], 0.001);
      if (!free) continue;
      scene.objects.push_back({c.name, c.id, X, 0});
      poses.push_back(pose);
      if (c.kind == ShapeKind::kBox)
        supports.push_back(Support{position.z() + up_half, foot_x, foot_y});
      else
        supports.push_back(std::nullopt);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("GenerateScene: could not place object " + std::to_string(i + 1) + " of " +
                               std::to_string(config.object_count) + " (seed " + std::to_string(seed) +
                               "); lower object_count or raise placement_radius_m");
  }
  return scene;
}

const std::string& KitchenFig4Yaml() {
  // After the paper's Fig. 4a. Its list (two stacked look-alike soup boxes, two jam tins, a
  // salt box, a tomato soup can, a ham tin, two teas, a chocolate box) counts 10 objects of
  // 9 classes; the 11th here is a second tomato soup can.
  static const std::string yaml = R"(name: kitchen-fig4
table_size_m: [1.2, 0.8]
objects:
  - {class: soup_box_blue, position_m: [-0.06, 0.08, 0.02], rotation_vector: [1.5707963267948966, 0, 0], yaw_rad: 0.3}
  - {class: soup_box_green, position_m: [-0.05, 0.085, 0.06], rotation_vector: [1.5707963267948966, 0, 0], yaw_rad: 0.45}
  - {class: jam_tin_strawberry, position_m: [0.14, 0.13, 0.0325], yaw_rad: 0.4}
  - {class: jam_tin_strawberry, position_m: [0.24, 0.03, 0.0325], yaw_rad: -1.1}
  - {class: salt_box, position_m: [-0.24, -0.06, 0.07], yaw_rad: 0.5}
  - {class: soup_can_tomato, position_m: [0.06, -0.10, 0.0525], yaw_rad: 2.0}
  - {class: soup_can_tomato, position_m: [0.17, -0.16, 0.0525], yaw_rad: -0.6}
  - {class: ham_tin, position_m: [-0.08, -0.17, 0.02], yaw_rad: -0.2}
  - {class: tea_green, position_m: [0.30, 0.20, 0.0375], yaw_rad: 1.2}
  - {class: tea_black, position_m: [-0.27, 0.20, 0.0375], yaw_rad: -0.4}
  - {class: chocolate_milk, position_m: [0.06, 0.28, 0.015], yaw_rad: 0.1}
)";
  return yaml;
}

std::vector<std::string> KitchenFig4ClassNames() {
  return {"soup_box_blue", "soup_box_green", "jam_tin_strawberry", "salt_box",      "soup_can_tomato",
          "ham_tin",       "tea_green",      "tea_black",          "chocolate_milk"};
}

Scene KitchenFig4(const ObjectDatabase& db) { return ParseScene(KitchenFig4Yaml(), "kitchen-fig4", db); }

Scene SceneFromSpec(const std::string& text, const ObjectDatabase& db) {
  if (text == "kitchen-fig4") {
    auto scene = KitchenFig4(db);
    if (scene.name.empty()) scene.name = "kitchen-fig4";
    return scene;
  }
  if (text.rfind("random:", 0) == 0) {
    const auto second = text.find(':', 7);
    std::uint64_t seed = 0;
    int count = 0;
    const char* end = text.data() + text.size();
    if (second == std::string::npos ||
        std::from_chars(text.data() + 7, text.data() + second, seed).ptr != text.data() + second ||
        std::from_chars(text.data() + second + 1, end, count).ptr != end || count < 0 || count > 100)
      throw std::invalid_argument("'" + text + "' is not random:<seed>:<n> with n in [0, 100]");
    SceneGeneratorConfig generator;
    generator.object_count = count;
    auto scene = GenerateScene(db, generator, seed);
    scene.name = text;
    return scene;
  }
  auto scene = LoadScene(text, db);
  if (scene.name.empty()) scene.name = std::filesystem::path(text).stem().string();
  return scene;
}

}  // namespace nextview::sim
