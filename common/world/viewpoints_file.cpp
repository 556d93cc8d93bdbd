// Reading and writing viewpoints files (format: README, "World and viewpoints").

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <vector>

#include "common/world/world.hpp"

namespace nextview::world {

namespace {

/// A unit quaternion is given to this (its norm's distance from 1), then normalised: enough
/// for numbers written with a few digits, tight enough to catch a wrong one.
constexpr double kQuaternionNormTolerance = 1e-3;

/// Reads one file's nodes, each problem thrown as a ViewpointsFileError at the node's line.
class FileReader {
 public:
  explicit FileReader(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& field, const std::string& message) const {
    const YAML::Mark mark = at.Mark();
    throw ViewpointsFileError(path_, mark.line >= 0 ? mark.line + 1 : 0, field, message);
  }

  /// Throws for a key of `map` not in `known`, listing the known ones.
  void RejectUnknownKeys(const YAML::Node& map, const std::string& prefix,
                         const std::vector<std::string>& known) const {
    for (const auto& entry : map) {
      const std::string key = entry.first.Scalar();
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      Fail(entry.first, prefix.empty() ? key : prefix + "." + key, "unknown key (known: " + list + ")");
    }
  }

  /// map[key], which must be there.
  YAML::Node Required(const YAML::Node& map, const std::string& key, const std::string& field) const {
    const YAML::Node node = map[key];
    if (!node) Fail(map, field, "missing");
    return node;
  }

  double Number(const YAML::Node& node, const std::string& field) const {
    double value = 0.0;
    try {
      if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected a number, got '" + YAML::Dump(node) + "'");
    }
    if (!std::isfinite(value)) Fail(node, field, node.Scalar() + " is not a finite number");
    return value;
  }

  /// A list of `size` finite numbers.
  Eigen::VectorXd Numbers(const YAML::Node& node, const std::string& field, std::size_t size, const char* what) const {
    if (!node.IsSequence() || node.size() != size) Fail(node, field, std::string("expected ") + what);
    Eigen::VectorXd values(static_cast<Eigen::Index>(size));
    for (std::size_t i = 0; i < size; ++i)
      values(static_cast<Eigen::Index>(i)) = Number(node[i], field + "[" + std::to_string(i) + "]");
    return values;
  }

  std::uint32_t Id(const YAML::Node& node, const std::string& field) const {
    long long id = 0;
    try {
      if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
      id = node.as<long long>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected a positive integer, got '" + YAML::Dump(node) + "'");
    }
    if (id < 1 || id > std::numeric_limits<std::uint32_t>::max())
      Fail(node, field,
           std::to_string(id) + " is not in [1, " + std::to_string(std::numeric_limits<std::uint32_t>::max()) +
               "] (0 is no viewpoint)");
    return static_cast<std::uint32_t>(id);
  }

  Viewpoint ReadViewpoint(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) Fail(node, field, "expected a map (id, name, position, orientation, reachable)");
    RejectUnknownKeys(node, field, {"id", "name", "position", "orientation", "reachable"});
    Viewpoint vp;
    vp.id = Id(Required(node, "id", field + ".id"), field + ".id");
    vp.name = "VP" + std::to_string(vp.id);
    if (const YAML::Node name = node["name"]) {
      if (!name.IsScalar()) Fail(name, field + ".name", "expected a string");
      vp.name = name.Scalar();
    }
    const std::string position_field = field + ".position";
    const Eigen::Vector3d p_world_camera_m =
        Numbers(Required(node, "position", position_field), position_field, 3, "[x, y, z] (m)");
    const std::string orientation_field = field + ".orientation";
    const YAML::Node orientation = Required(node, "orientation", orientation_field);
    const Eigen::Vector4d xyzw = Numbers(orientation, orientation_field, 4, "[x, y, z, w] (a unit quaternion)");
    if (std::abs(xyzw.norm() - 1.0) > kQuaternionNormTolerance)
      Fail(orientation, orientation_field,
           fmt::format("quaternion norm {:.4g} is not 1 (within {:g})", xyzw.norm(), kQuaternionNormTolerance));
    const Eigen::Quaterniond q_world_camera(xyzw(3), xyzw(0), xyzw(1), xyzw(2));
    vp.X_world_camera = Eigen::Translation3d(p_world_camera_m) * q_world_camera.normalized();
    if (const YAML::Node reachable = node["reachable"]) {
      try {
        vp.reachable = reachable.as<bool>();
      } catch (const YAML::Exception&) {
        Fail(reachable, field + ".reachable", "expected true or false, got '" + YAML::Dump(reachable) + "'");
      }
    }
    return vp;
  }

  std::vector<Viewpoint> ReadViewpoints(const YAML::Node& root) const {
    const YAML::Node list = Required(root, "viewpoints", "viewpoints");
    if (!list.IsSequence() || list.size() == 0) Fail(list, "viewpoints", "expected a list of at least one viewpoint");
    std::vector<Viewpoint> viewpoints;
    std::map<std::uint32_t, std::size_t> index_of_id;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string field = "viewpoints[" + std::to_string(i) + "]";
      viewpoints.push_back(ReadViewpoint(list[i], field));
      const auto [seen, inserted] = index_of_id.emplace(viewpoints.back().id, i);
      if (!inserted)
        Fail(list[i]["id"], field + ".id",
             "id " + std::to_string(viewpoints.back().id) + " is already viewpoints[" + std::to_string(seen->second) +
                 "]'s");
    }
    return viewpoints;
  }

  /// N rows of N finite, non-negative numbers, zero on the diagonal (staying costs nothing).
  Eigen::MatrixXd ReadTravelCost(const YAML::Node& node, std::size_t n) const {
    const std::string what = fmt::format("a list of {} rows of {} numbers (one per viewpoint)", n, n);
    if (!node.IsSequence() || node.size() != n) Fail(node, "travel_cost", "expected " + what);
    Eigen::MatrixXd cost(n, n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string row_field = "travel_cost[" + std::to_string(i) + "]";
      const Eigen::VectorXd row = Numbers(node[i], row_field, n, what.c_str());
      for (std::size_t j = 0; j < n; ++j) {
        const auto jj = static_cast<Eigen::Index>(j);
        const std::string field = row_field + "[" + std::to_string(j) + "]";
        if (row(jj) < 0.0) Fail(node[i][j], field, node[i][j].Scalar() + " is negative");
        if (i == j && row(jj) != 0.0)
          Fail(node[i][j], field, node[i][j].Scalar() + " is not 0 (staying where the camera is costs nothing)");
      }
      cost.row(static_cast<Eigen::Index>(i)) = row.transpose();
    }
    return cost;
  }

  ViewpointSet Read() const {
    if (!std::filesystem::exists(path_)) throw ViewpointsFileError(path_, 0, "", "no such file");
    YAML::Node root;
    try {
      root = YAML::LoadFile(path_.string());
    } catch (const YAML::ParserException& e) {
      throw ViewpointsFileError(path_, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "malformed YAML: " + e.msg);
    } catch (const YAML::Exception& e) {
      throw ViewpointsFileError(path_, 0, "", std::string("cannot be read: ") + e.what());
    }
    if (!root.IsMap()) Fail(root, "", "expected a map with viewpoints: (and optionally travel_cost:)");
    RejectUnknownKeys(root, "", {"viewpoints", "travel_cost"});
    ViewpointSet set;
    set.viewpoints = ReadViewpoints(root);
    if (const YAML::Node cost = root["travel_cost"]) set.travel_cost = ReadTravelCost(cost, set.viewpoints.size());
    return set;
  }

 private:
  std::filesystem::path path_;
};

/// A scalar as YAML writes it (quoted where plain text would read as something else).
std::string YamlScalar(const std::string& text) {
  YAML::Emitter out;
  out << text;
  return out.c_str();
}

}  // namespace

ViewpointSet ReadViewpointsFile(const std::filesystem::path& path) { return FileReader(path).Read(); }

void WriteViewpointsFile(const std::filesystem::path& path, const ViewpointSet& set) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "# nextview viewpoints file (`nextview viewpoints check FILE` reads it back).\n"
         "# Each viewpoint: id (a positive integer, unique), name, and the pose of the camera's left\n"
         "# optical frame (x right, y down, z forward) in the world frame: position [x, y, z] in m and\n"
         "# orientation [x, y, z, w], a unit quaternion, vector part first, scalar w last.\n"
         "# reachable: false marks a viewpoint the planner never sends the camera to.\n"
         "# travel_cost (optional): row i lists the cost of moving from viewpoints[i] to each\n"
         "# viewpoint in file order (0 on the diagonal); without it the planner's cost_per_rad and\n"
         "# cost_per_m price a move by its angle and distance.\n"
         "viewpoints:\n";
  // "{}" writes a double's shortest text that reads back to the same double.
  for (const auto& vp : set.viewpoints) {
    const Eigen::Vector3d p = vp.X_world_camera.translation();
    const Eigen::Quaterniond q(vp.X_world_camera.linear());
    out << fmt::format("  - id: {}\n    name: {}\n    position: [{}, {}, {}]\n    orientation: [{}, {}, {}, {}]\n",
                       vp.id, YamlScalar(vp.name), p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
    if (!vp.reachable) out << "    reachable: false\n";
  }
  if (set.travel_cost) {
    out << "travel_cost:\n";
    const Eigen::MatrixXd& cost = *set.travel_cost;
    for (Eigen::Index i = 0; i < cost.rows(); ++i) {
      out << "  - [";
      for (Eigen::Index j = 0; j < cost.cols(); ++j) out << (j ? ", " : "") << fmt::format("{}", cost(i, j));
      out << "]\n";
    }
  }
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace nextview::world
