#pragma once
/// @file
/// The world every component shares: the world frame's name, the workspace box on the table,
/// and the viewpoints the camera can be sent to (a viewpoints file, else a ring around the
/// table). One `world:` section of the configuration, read by camera, recognizer, scene
/// model and planner alike, so they cannot disagree.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"

namespace nextview::world {

/// A place the camera can be sent to.
struct Viewpoint {
  std::uint32_t id{0};                                              ///< positive, unique in its set
  std::string name;                                                 ///< e.g. "VP6"
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};  ///< left optical frame
  bool reachable{true};                                             ///< false: never planned to (reported unreachable)
};

/// The candidate viewpoints, in file (or ring) order.
struct ViewpointSet {
  std::vector<Viewpoint> viewpoints;
  /// Optional movement costs: travel_cost(i, j) from viewpoints[i] to viewpoints[j] (e.g.
  /// measured travel times); replaces the planner's angle-and-distance cost between viewpoints.
  /// Square, of the set's size, finite, non-negative, zero on the diagonal.
  std::optional<Eigen::MatrixXd> travel_cost;

  /// The viewpoint with this id; nullptr if none.
  [[nodiscard]] const Viewpoint* Find(std::uint32_t id) const;
  /// The index of the viewpoint with this id in `viewpoints`; nullopt if none.
  [[nodiscard]] std::optional<std::size_t> IndexOf(std::uint32_t id) const;
  /// The viewpoint a camera at X_world_camera stands at: the nearest one (by position) within
  /// tolerance_m of its position and tolerance_rad of its orientation; nullptr for none.
  [[nodiscard]] const Viewpoint* At(const Eigen::Isometry3d& X_world_camera, double tolerance_m,
                                    double tolerance_rad) const;
};

/// The `world:` section every component reads.
struct WorldConfig {
  /// The world frame's name: the frame_id of every world-frame message.
  std::string frame{"world"};
  /// The workspace box (world frame, axis-aligned): its bottom face is the table top, where
  /// objects stand. The scene model maps it (plus margins), the planner explores it.
  double workspace_center_x_m{0.0};
  double workspace_center_y_m{0.0};
  double workspace_center_z_m{0.15};
  double workspace_size_x_m{1.2};
  double workspace_size_y_m{0.8};
  double workspace_size_z_m{0.3};
  /// A viewpoints file (ReadViewpointsFile; relative paths from the working directory);
  /// empty: the ring (ring_* options) around the table-top centre.
  std::string viewpoints_file;
  /// The ring (ring_* options): used when viewpoints_file is empty.
  sim::ViewpointConfig ring;
  /// Where the robot starts: an id of the viewpoint set.
  std::uint32_t start_viewpoint{6};
  /// A measured camera pose this close to a viewpoint stands at it.
  double viewpoint_tolerance_m{0.05};
  double viewpoint_tolerance_rad{0.1};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("frame", frame, "the world frame's name (frame_id of every world-frame message)");
    v("workspace_center_x_m", workspace_center_x_m, "workspace box centre, world x (m)", Range<double>{-100.0, 100.0});
    v("workspace_center_y_m", workspace_center_y_m, "workspace box centre, world y (m)", Range<double>{-100.0, 100.0});
    v("workspace_center_z_m", workspace_center_z_m,
      "workspace box centre, world z (m); its bottom face (centre - size / 2) is the table top",
      Range<double>{-100.0, 100.0});
    v("workspace_size_x_m", workspace_size_x_m, "workspace box length along world x (m)", Range<double>{0.01, 100.0});
    v("workspace_size_y_m", workspace_size_y_m, "workspace box width along world y (m)", Range<double>{0.01, 100.0});
    v("workspace_size_z_m", workspace_size_z_m, "workspace box height above the table top (m)",
      Range<double>{0.01, 100.0});
    v("viewpoints_file", viewpoints_file,
      "viewpoints file (YAML: nextview viewpoints ring -o FILE writes one); empty: the ring_* ring");
    config::Prefixed<V> r{v, "ring_"};
    ring.Visit(r);
    v("start_viewpoint", start_viewpoint, "viewpoint id the robot starts at",
      Range<std::uint32_t>{1, ~std::uint32_t{0}});
    v("viewpoint_tolerance_m", viewpoint_tolerance_m, "a measured camera pose this close stands at a viewpoint (m)",
      Range<double>{0.0, 10.0});
    v("viewpoint_tolerance_rad", viewpoint_tolerance_rad,
      "a measured camera pose turned by less than this stands at a viewpoint (rad)", Range<double>{0.0, 3.1416});
  }
  /// @throws config::ConfigError when frame is empty.
  void Validate() const;

  /// The workspace box's corners (world frame, m).
  [[nodiscard]] Eigen::Vector3d WorkspaceMin() const;
  [[nodiscard]] Eigen::Vector3d WorkspaceMax() const;
  /// The centre of the workspace's bottom face: the ring's centre.
  [[nodiscard]] Eigen::Vector3d TableTopCenter() const;
};

/// A viewpoints file that cannot be used: names the file, the line (1-based; 0 when the
/// problem has none, as a missing file) and the field, e.g.
/// `views.yaml:14: viewpoints[3].orientation: quaternion norm 0.82 is not 1 (within 1e-3)`.
/// A config::ConfigError, so the command line exits 2 on it.
class ViewpointsFileError : public config::ConfigError {
 public:
  ViewpointsFileError(const std::filesystem::path& file, int line, const std::string& field,
                      const std::string& message);
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }

 private:
  std::filesystem::path file_;
  int line_;
};

/// config::Load<WorldConfig>(config_root, "world"). @throws config::ConfigError.
WorldConfig LoadWorld(const YAML::Node& config_root);

/// The viewpoints the world configures: viewpoints_file's, else the ring's around the
/// table-top centre (ids 1..N). Checks that start_viewpoint is one of them.
/// @throws ViewpointsFileError for a bad file; config::ConfigError for a start_viewpoint
/// that is not in the set.
ViewpointSet LoadViewpoints(const WorldConfig& world);

/// Reads a viewpoints file (format: README, "World and viewpoints"; WriteViewpointsFile's
/// header). Quaternions are normalised.
/// @throws ViewpointsFileError naming file, line and field.
ViewpointSet ReadViewpointsFile(const std::filesystem::path& path);

/// Writes `set` as a viewpoints file that ReadViewpointsFile reads back exactly (numbers in
/// their shortest text that round-trips). @throws std::runtime_error when it cannot be written.
void WriteViewpointsFile(const std::filesystem::path& path, const ViewpointSet& set);

/// The ring's viewpoints (sim::MakeViewpoints) moved by p_world_center_m (the table-top
/// centre; zero: as MakeViewpoints), ids 1..N, names "VP<id>", all reachable, no travel costs.
ViewpointSet RingViewpoints(const sim::ViewpointConfig& ring,
                            const Eigen::Vector3d& p_world_center_m = Eigen::Vector3d::Zero());

}  // namespace nextview::world
