#pragma once
/// @file
/// The scene-model server's core (no DDS): the probabilistic scene (estimation::Scene), the
/// existence of each instance, the OctoMap, and the step that fuses one measurement
/// (validate -> transition if the camera moved -> association + Bayes update -> negative
/// information). The DDS node (node.hpp) converts messages at the edge and calls this.
///
/// Thread-safety: none; one thread (the node's loop) owns it. Copies are independent.

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/estimation/scene.hpp"
#include "components/scene_model/config.hpp"
#include "components/scene_model/occupancy_map.hpp"
#include "components/scene_model/registration.hpp"

namespace nextview::scene_model {

/// One measurement, decoded (its detections already passed the message checks).
struct Observation {
  std::uint64_t sequence{0};
  std::uint32_t viewpoint_id{0};
  /// World <- left optical frame at capture time.
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  std::vector<estimation::Detection> detections;
  /// Index of each detection in the original message (for messages); empty: 0, 1, 2, ...
  std::vector<std::size_t> message_index;
};

/// A rejected input: `kind` is a stable counter name (estimation::InvalidInputKindName, or
/// "old_sequence"), `message` names the field.
struct Rejection {
  std::string kind;
  std::string message;
};

struct ApplyResult {
  /// False when the whole measurement was rejected (then the model is unchanged).
  bool applied{false};
  std::vector<Rejection> rejections;
  bool transition_applied{false};
  /// Per accepted detection: the instance it updated or created.
  std::vector<estimation::InstanceId> instance_of_detection;
  /// Instances that negative information removed.
  std::vector<estimation::InstanceId> removed;
  /// The view's pose correction (register_views; applied only after a move).
  Registration registration;
};

/// Everything the server keeps between measurements (what a snapshot holds, octomap aside).
struct ServerState {
  estimation::Scene scene;
  /// instance id -> P(exists); same keys as scene.objects.
  std::map<estimation::InstanceId, double> existence;
  /// Updates applied so far (SceneModel.sequence_number).
  std::uint64_t model_sequence{0};
  /// Sequence number of the last fused measurement (valid when model_sequence > 0).
  std::uint64_t measurement_sequence{0};
  /// Camera pose of the last fused measurement.
  std::optional<Eigen::Isometry3d> X_world_last_camera;

  /// Exact equality (doubles bit for bit).
  bool operator==(const ServerState& other) const;
};

class SceneModelServer {
 public:
  /// @pre config valid (config.Validate()).
  /// Class shapes come from the catalogue (sim::CatalogueClasses): no database build needed.
  explicit SceneModelServer(ServerConfig config);
  ~SceneModelServer();
  SceneModelServer(SceneModelServer&&) noexcept;
  SceneModelServer& operator=(SceneModelServer&&) noexcept;

  /// Fuses one measurement; see the file comment. Detections that are bad (non-finite,
  /// covariance not positive definite, weights not summing to one, unknown class) are
  /// rejected one by one while the others go on; an old or repeated sequence number (or a bad
  /// camera pose) rejects the whole measurement. Rejected input leaves the state unchanged.
  ApplyResult Apply(const Observation& observation);

  /// Inserts a world-frame point cloud seen from `p_world_sensor` (rays clear free space).
  void InsertCloud(std::span<const Eigen::Vector3f> points_world, const Eigen::Vector3d& p_world_sensor);

  const ServerState& state() const { return state_; }
  const estimation::Scene& scene() const { return state_.scene; }
  const ServerConfig& config() const { return config_; }
  const estimation::ShapeLookup& shapes() const { return shapes_; }
  OccupancyMap& map() { return *map_; }
  const OccupancyMap& map() const { return *map_; }

  /// Whether an instance at this mean position (its heaviest component) should have been
  /// detected from X_world_camera: in the frustum and range, and no other object's shape nor
  /// an occupied voxel on the ray. Exposed for tests and the README's model.
  bool ShouldBeVisible(const estimation::ObjectHypothesis& object, const Eigen::Isometry3d& X_world_camera) const;

  /// Writes the state (and the map beside it) to config.snapshot_file atomically; no-op
  /// without a snapshot file. @throws std::runtime_error when the file cannot be written.
  void SaveSnapshot() const;
  /// Writes the map to <snapshot_file>.ot atomically (after each cloud); no-op without one.
  void SaveMapSnapshot() const;
  /// Restores the state (and the map) from config.snapshot_file when it exists.
  /// @return whether a snapshot was found. @throws std::runtime_error for a corrupt one.
  bool RestoreSnapshot();
  /// Replaces the state (tests, restore). @pre a state this server produced.
  void SetState(ServerState state) { state_ = std::move(state); }
  /// A new episode: no objects and an empty map; the model sequence goes on increasing (so
  /// that readers take the empty model as news), the measurement sequence starts again at 0.
  void Reset();

 private:
  bool VisibleAmong(const estimation::Scene& scene, const estimation::ObjectHypothesis& object,
                    const Eigen::Isometry3d& X_world_camera) const;

  ServerConfig config_;
  std::shared_ptr<const std::map<estimation::ClassId, estimation::ObjectShape>> shape_table_;
  estimation::ShapeLookup shapes_;
  ServerState state_;
  std::unique_ptr<OccupancyMap> map_;
};

/// Text form of a state with every double as a hex float (exact); ParseState reads it back.
std::string FormatState(const ServerState& state);
/// @throws std::runtime_error naming the line for malformed text.
ServerState ParseState(const std::string& text);

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so a
/// reader (or a restart after SIGKILL) sees the old or the new file, never a part. With
/// `sync`, the data reach the disk before the rename (a power loss keeps one of them too).
void WriteFileAtomically(const std::string& path, const std::string& bytes, bool sync = true);

}  // namespace nextview::scene_model
