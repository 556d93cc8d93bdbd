#include "common/world/world.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>

namespace nextview::world {

namespace {

/// "views.yaml:14: viewpoints[3].orientation", "views.yaml: " without line or field.
std::string Where(const std::filesystem::path& file, int line, const std::string& field) {
  std::string where = file.string();
  if (line > 0) where += fmt::format(":{}", line);
  if (!field.empty()) where += fmt::format(": {}", field);
  return where;
}

}  // namespace

ViewpointsFileError::ViewpointsFileError(const std::filesystem::path& file, int line, const std::string& field,
                                         const std::string& message)
    : config::ConfigError(Where(file, line, field), message), file_(file), line_(line) {}

const Viewpoint* ViewpointSet::Find(std::uint32_t id) const {
  const auto index = IndexOf(id);
  return index ? &viewpoints[*index] : nullptr;
}

std::optional<std::size_t> ViewpointSet::IndexOf(std::uint32_t id) const {
  for (std::size_t i = 0; i < viewpoints.size(); ++i)
    if (viewpoints[i].id == id) return i;
  return std::nullopt;
}

const Viewpoint* ViewpointSet::At(const Eigen::Isometry3d& X_world_camera, double tolerance_m,
                                  double tolerance_rad) const {
  const Viewpoint* nearest = nullptr;
  double nearest_m = std::numeric_limits<double>::infinity();
  for (const auto& vp : viewpoints) {
    const double distance_m = (vp.X_world_camera.translation() - X_world_camera.translation()).norm();
    const double angle_rad =
        Eigen::AngleAxisd(vp.X_world_camera.linear().transpose() * X_world_camera.linear()).angle();
    if (distance_m <= tolerance_m && std::abs(angle_rad) <= tolerance_rad && distance_m < nearest_m) {
      nearest = &vp;
      nearest_m = distance_m;
    }
  }
  return nearest;
}

void WorldConfig::Validate() const {
  if (frame.empty()) throw config::ConfigError("world.frame", "must not be empty");
}

Eigen::Vector3d WorldConfig::WorkspaceMin() const {
  return {workspace_center_x_m - workspace_size_x_m / 2, workspace_center_y_m - workspace_size_y_m / 2,
          workspace_center_z_m - workspace_size_z_m / 2};
}

Eigen::Vector3d WorldConfig::WorkspaceMax() const {
  return {workspace_center_x_m + workspace_size_x_m / 2, workspace_center_y_m + workspace_size_y_m / 2,
          workspace_center_z_m + workspace_size_z_m / 2};
}

Eigen::Vector3d WorldConfig::TableTopCenter() const {
  return {workspace_center_x_m, workspace_center_y_m, workspace_center_z_m - workspace_size_z_m / 2};
}

WorldConfig LoadWorld(const YAML::Node& config_root) { return config::Load<WorldConfig>(config_root, "world"); }

ViewpointSet RingViewpoints(const sim::ViewpointConfig& ring, const Eigen::Vector3d& p_world_center_m) {
  ViewpointSet set;
  for (const auto& vp : sim::MakeViewpoints(ring)) {
    Eigen::Isometry3d X_world_camera = vp.X_world_camera;
    // Added only where there is an offset, so the default ring is bit for bit MakeViewpoints'.
    if (!p_world_center_m.isZero(0.0)) X_world_camera.pretranslate(p_world_center_m);
    set.viewpoints.push_back({vp.id, fmt::format("VP{}", vp.id), X_world_camera, true});
  }
  return set;
}

ViewpointSet LoadViewpoints(const WorldConfig& world) {
  ViewpointSet set = world.viewpoints_file.empty() ? RingViewpoints(world.ring, world.TableTopCenter())
                                                   : ReadViewpointsFile(world.viewpoints_file);
  if (!set.Find(world.start_viewpoint)) {
    constexpr std::size_t kIdsShown = 12;
    std::vector<std::uint32_t> ids;
    for (std::size_t i = 0; i < set.viewpoints.size() && i < kIdsShown; ++i) ids.push_back(set.viewpoints[i].id);
    const std::string more =
        set.viewpoints.size() > kIdsShown ? fmt::format(", ... {} in all", set.viewpoints.size()) : "";
    const std::string source = world.viewpoints_file.empty() ? "the ring" : world.viewpoints_file;
    throw config::ConfigError("world.start_viewpoint",
                              fmt::format("{} is not a viewpoint of {} (ids: {}{})", world.start_viewpoint, source,
                                          fmt::join(ids, ", "), more));
  }
  return set;
}

}  // namespace nextview::world
