#include "components/scene_model/server.hpp"

#include "components/scene_model/registration.hpp"

#include <unistd.h>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/estimation/errors.hpp"
#include "common/perception/visibility.hpp"
#include "common/sim/database.hpp"
#include "common/sim/rng.hpp"

namespace nextview::scene_model {
namespace {

using estimation::InstanceId;
using estimation::InvalidInput;
using estimation::InvalidInputKind;
using estimation::ObjectHypothesis;

std::string KindName(InvalidInputKind kind) { return std::string(estimation::InvalidInputKindName(kind)); }

/// The component that stands for the object in visibility tests: the heaviest one.
const estimation::MixtureComponent& Heaviest(const ObjectHypothesis& object) {
  const auto& c = object.belief.components;
  std::size_t best = 0;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (c[k].weight > c[best].weight) best = k;
  return c[best];
}

void CheckFinitePose(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) throw InvalidInput(InvalidInputKind::kNonFinite, "camera_pose: not finite");
  const Eigen::Matrix3d R = X.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw InvalidInput(InvalidInputKind::kInvalidArgument, "camera_pose: rotation is not orthonormal");
}

bool Same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <class M>
bool SameMatrix(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!Same(a.data()[i], b.data()[i])) return false;
  return true;
}

}  // namespace

void ServerConfig::Validate() const {
  try {
    estimation.Validate();
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError("estimation", e.what());
  }
  auto ordered = [](const char* field, double lo, double hi) {
    if (!(lo < hi)) throw config::ConfigError(field, "must be above the matching minimum");
  };
  ordered("max_range_m", min_range_m, max_range_m);
  if (existence_threshold >= initial_existence && negative_information)
    throw config::ConfigError("existence_threshold", "must be below initial_existence");
  if (octomap_markers_resolution_m < octomap_resolution_m)
    throw config::ConfigError("octomap_markers_resolution_m",
                              "must be at least octomap_resolution_m (the markers cannot be finer than the map)");
}

bool ServerState::operator==(const ServerState& other) const {
  if (model_sequence != other.model_sequence || measurement_sequence != other.measurement_sequence) return false;
  if (X_world_last_camera.has_value() != other.X_world_last_camera.has_value()) return false;
  if (X_world_last_camera && !SameMatrix(X_world_last_camera->matrix(), other.X_world_last_camera->matrix()))
    return false;
  if (scene.next_instance_id != other.scene.next_instance_id) return false;
  if (scene.objects.size() != other.scene.objects.size()) return false;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& a = scene.objects[i];
    const auto& b = other.scene.objects[i];
    if (a.instance_id != b.instance_id || a.observations != b.observations) return false;
    if (a.belief.components.size() != b.belief.components.size()) return false;
    for (std::size_t k = 0; k < a.belief.components.size(); ++k) {
      const auto& ca = a.belief.components[k];
      const auto& cb = b.belief.components[k];
      if (ca.class_id != cb.class_id || !Same(ca.weight, cb.weight) ||
          !SameMatrix(ca.gaussian.mean, cb.gaussian.mean) ||
          !SameMatrix(ca.gaussian.covariance, cb.gaussian.covariance))
        return false;
    }
  }
  if (existence.size() != other.existence.size()) return false;
  for (const auto& [id, e] : existence) {
    const auto it = other.existence.find(id);
    if (it == other.existence.end() || !Same(e, it->second)) return false;
  }
  return true;
}

namespace {
std::unique_ptr<OccupancyMap> MakeMap(const ServerConfig& config) {
  MapBounds bounds;
  bounds.min_world_m = config.workspace_min_world_m - Eigen::Vector3d(0.0, 0.0, config.octomap_margin_below_m);
  bounds.max_world_m = config.workspace_max_world_m + Eigen::Vector3d(0.0, 0.0, config.octomap_margin_above_m);
  return std::make_unique<OccupancyMap>(config.octomap_resolution_m, bounds, config.octomap_max_range_m);
}
}  // namespace

SceneModelServer::SceneModelServer(ServerConfig config) : config_(std::move(config)) {
  auto table = std::make_shared<std::map<estimation::ClassId, estimation::ObjectShape>>();
  for (const auto& c : sim::CatalogueClasses()) (*table)[c.id] = c.shape;
  shape_table_ = table;
  shapes_ = [table = shape_table_](estimation::ClassId id) -> const estimation::ObjectShape* {
    const auto it = table->find(id);
    return it == table->end() ? nullptr : &it->second;
  };
  map_ = MakeMap(config_);
}

void SceneModelServer::Reset() {
  ServerState empty;
  empty.model_sequence = state_.model_sequence + 1;
  state_ = std::move(empty);
  map_ = MakeMap(config_);
}

SceneModelServer::~SceneModelServer() = default;
SceneModelServer::SceneModelServer(SceneModelServer&&) noexcept = default;
SceneModelServer& SceneModelServer::operator=(SceneModelServer&&) noexcept = default;

ApplyResult SceneModelServer::Apply(const Observation& observation) {
  ApplyResult result;
  const std::string where = "measurement " + std::to_string(observation.sequence);
  if (state_.model_sequence > 0 && observation.sequence <= state_.measurement_sequence) {
    result.rejections.push_back({"old_sequence", where + ": sequence_number is not above the last fused one (" +
                                                     std::to_string(state_.measurement_sequence) + ")"});
    return result;
  }
  try {
    CheckFinitePose(observation.X_world_camera);
  } catch (const InvalidInput& e) {
    result.rejections.push_back({KindName(e.kind()), where + ": " + e.what()});
    return result;
  }

  // Validate every detection before anything changes; bad ones drop out alone.
  std::vector<estimation::Detection> accepted;
  accepted.reserve(observation.detections.size());
  for (std::size_t i = 0; i < observation.detections.size(); ++i) {
    const std::size_t index = i < observation.message_index.size() ? observation.message_index[i] : i;
    const std::string field = where + ": detections[" + std::to_string(index) + "]";
    const auto& detection = observation.detections[i];
    try {
      estimation::Validate(detection);
      const auto& components = detection.likelihood.components;
      for (std::size_t k = 0; k < components.size(); ++k)
        if (shapes_(components[k].class_id) == nullptr)
          throw InvalidInput(InvalidInputKind::kUnknownClass, "components[" + std::to_string(k) + "].class_id: " +
                                                                  std::to_string(components[k].class_id) +
                                                                  " is not a class of the object database");
      accepted.push_back(detection);
    } catch (const InvalidInput& e) {
      result.rejections.push_back({KindName(e.kind()), field + ": " + e.what()});
    }
  }

  // Work on a copy: the update either commits whole or leaves the state as it was.
  ServerState next = state_;
  const auto& X_wc = observation.X_world_camera;
  if (next.X_world_last_camera) {
    const Eigen::Isometry3d delta = next.X_world_last_camera->inverse() * X_wc;
    const double moved_m = delta.translation().norm();
    const double turned_rad = Eigen::AngleAxisd(delta.linear()).angle();
    if (moved_m > config_.moved_threshold_m || turned_rad > config_.moved_threshold_rad) {
      estimation::ApplyTransition(next.scene, estimation::TransitionModel::FromConfig(config_.estimation));
      result.transition_applied = true;
      if (config_.register_views) result.registration = RegisterToModel(next.scene, accepted, RegistrationConfig{});
    }
  }
  std::mt19937_64 rng(sim::Mix64(config_.seed ^ sim::Mix64(observation.sequence)));
  estimation::SceneUpdateReport report;
  try {
    report = estimation::UpdateScene(next.scene, accepted, shapes_, config_.estimation, rng);
  } catch (const InvalidInput& e) {
    result.rejections.push_back({KindName(e.kind()), where + ": " + e.what()});
    result.transition_applied = false;
    return result;
  }
  result.instance_of_detection = report.instance_of_detection;

  // Existence: detections confirm, and (negative information) visible misses weaken.
  const double pd = config_.detection_probability, pfa = config_.false_alarm_probability;
  std::map<InstanceId, bool> detected;
  for (const InstanceId id : report.instance_of_detection)
    if (id != 0) detected[id] = true;
  for (const auto& object : next.scene.objects) {
    auto [it, inserted] = next.existence.try_emplace(object.instance_id, config_.initial_existence);
    double& e = it->second;
    if (detected.count(object.instance_id)) {
      e = e * pd / (e * pd + (1.0 - e) * pfa);
    } else if (config_.negative_information && VisibleAmong(next.scene, object, X_wc)) {
      e = e * (1.0 - pd) / (e * (1.0 - pd) + (1.0 - e) * (1.0 - pfa));
    }
    (void)inserted;
  }
  if (config_.negative_information) {
    std::vector<ObjectHypothesis> kept;
    for (auto& object : next.scene.objects) {
      if (next.existence.at(object.instance_id) < config_.existence_threshold) {
        result.removed.push_back(object.instance_id);
        next.existence.erase(object.instance_id);
      } else {
        kept.push_back(std::move(object));
      }
    }
    next.scene.objects = std::move(kept);
  }

  next.model_sequence += 1;
  next.measurement_sequence = observation.sequence;
  next.X_world_last_camera = X_wc;
  state_ = std::move(next);
  result.applied = true;
  return result;
}

bool SceneModelServer::ShouldBeVisible(const ObjectHypothesis& object, const Eigen::Isometry3d& X_world_camera) const {
  return VisibleAmong(state_.scene, object, X_world_camera);
}

bool SceneModelServer::VisibleAmong(const estimation::Scene& scene, const ObjectHypothesis& object,
                                    const Eigen::Isometry3d& X_world_camera) const {
  const Eigen::Vector3d p_world = Heaviest(object).gaussian.mean.head<3>();
  const Eigen::Vector3d p_camera = X_world_camera.inverse() * p_world;
  const double z = p_camera.z();
  if (z < config_.min_range_m || z > config_.max_range_m) return false;
  const double u = config_.fx_px * p_camera.x() / z + config_.cx_px;
  const double v = config_.fy_px * p_camera.y() / z + config_.cy_px;
  const double m = config_.frustum_margin_px;
  if (u < m || v < m || u > config_.image_width_px - m || v > config_.image_height_px - m) return false;
  const Eigen::Vector3d p_camera_world = X_world_camera.translation();
  for (const auto& other : scene.objects) {
    if (other.instance_id == object.instance_id) continue;
    const auto& c = Heaviest(other);
    const estimation::ObjectShape* shape = shapes_(c.class_id);
    if (shape != nullptr &&
        perception::RayHitsShape(p_camera_world, p_world, *shape, estimation::IsometryFromPose(c.gaussian.mean),
                                 config_.occlusion_shrink_m))
      return false;
  }
  // Occupied voxels in front of the object (its own surface excluded) occlude it too.
  const estimation::ObjectShape* own = shapes_(Heaviest(object).class_id);
  const double own_radius_m = own != nullptr ? own->BoundingRadius() : 0.0;
  const Eigen::Vector3d ray = p_world - p_camera_world;
  const double stop_m = ray.norm() - own_radius_m - 2.0 * map_->resolution_m();
  if (stop_m > 0 && map_->SegmentBlocked(p_camera_world, p_camera_world + ray.normalized() * stop_m)) return false;
  return true;
}

void SceneModelServer::InsertCloud(std::span<const Eigen::Vector3f> points_world,
                                   const Eigen::Vector3d& p_world_sensor) {
  map_->Insert(points_world, p_world_sensor);
}

void SceneModelServer::SaveSnapshot() const {
  if (config_.snapshot_file.empty()) return;
  WriteFileAtomically(config_.snapshot_file, FormatState(state_), config_.snapshot_fsync);
}

void SceneModelServer::SaveMapSnapshot() const {
  if (config_.snapshot_file.empty()) return;
  WriteFileAtomically(config_.snapshot_file + ".ot", map_->FullData(), config_.snapshot_fsync);
}

bool SceneModelServer::RestoreSnapshot() {
  if (config_.snapshot_file.empty() || !std::filesystem::exists(config_.snapshot_file)) return false;
  auto read = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot be read");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
  };
  ServerState restored;
  try {
    restored = ParseState(read(config_.snapshot_file));
  } catch (const std::exception& e) {
    throw std::runtime_error(config_.snapshot_file + ": " + e.what());
  }
  const std::string map_file = config_.snapshot_file + ".ot";
  if (std::filesystem::exists(map_file)) {
    try {
      map_->ReadFullData(read(map_file));
    } catch (const std::exception& e) {
      throw std::runtime_error(map_file + ": " + e.what());
    }
  }
  state_ = std::move(restored);
  return true;
}

// --- Snapshot text: one record per line, every double as a C99 hex float (exact). ---

namespace {
void Hex(std::string& out, double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, " %a", x);
  out += buffer;
}
constexpr const char* kMagic = "nextview-scene-model-snapshot 1";
}  // namespace

std::string FormatState(const ServerState& state) {
  std::string out = kMagic;
  // Appended piece by piece (GCC 12 warns falsely on chained string + to_string).
  auto record = [&out](const char* keyword, std::uint64_t value) {
    out += '\n';
    out += keyword;
    out += ' ';
    out += std::to_string(value);
  };
  auto integer = [&out](std::uint64_t value) {
    out += ' ';
    out += std::to_string(value);
  };
  record("model_sequence", state.model_sequence);
  record("measurement_sequence", state.measurement_sequence);
  record("camera", state.X_world_last_camera ? 1 : 0);
  if (state.X_world_last_camera)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) Hex(out, state.X_world_last_camera->matrix()(r, c));
  record("next_instance_id", state.scene.next_instance_id);
  record("objects", state.scene.objects.size());
  for (const auto& object : state.scene.objects) {
    record("object", object.instance_id);
    integer(object.observations);
    const auto it = state.existence.find(object.instance_id);
    Hex(out, it == state.existence.end() ? 1.0 : it->second);
    integer(object.belief.components.size());
    for (const auto& c : object.belief.components) {
      record("component", c.class_id);
      Hex(out, c.weight);
      for (int i = 0; i < 6; ++i) Hex(out, c.gaussian.mean[i]);
      for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k) Hex(out, c.gaussian.covariance(r, k));
    }
  }
  out += "\nend\n";
  return out;
}

ServerState ParseState(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  std::istringstream fields;
  auto next_line = [&](const char* keyword) {
    ++line_number;
    if (!std::getline(in, line))
      throw std::runtime_error("line " + std::to_string(line_number) + ": expected '" + keyword + "', file ends");
    fields.clear();
    fields.str(line);
    std::string word;
    if (!(fields >> word) || word != keyword)
      throw std::runtime_error("line " + std::to_string(line_number) + ": expected '" + keyword + "'");
  };
  auto fail = [&](const char* what) { throw std::runtime_error("line " + std::to_string(line_number) + ": " + what); };
  auto number = [&]() -> double {
    std::string token;
    if (!(fields >> token)) fail("missing number");
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(x)) fail("malformed number");
    return x;
  };
  auto integer = [&]() -> std::uint64_t {
    std::string token;
    if (!(fields >> token)) fail("missing integer");
    char* end = nullptr;
    const unsigned long long x = std::strtoull(token.c_str(), &end, 10);
    if (end != token.c_str() + token.size() || token.empty() || token[0] == '-') fail("malformed integer");
    return x;
  };

  ++line_number;
  if (!std::getline(in, line) || line != kMagic) throw std::runtime_error("line 1: not a scene-model snapshot");
  ServerState state;
  next_line("model_sequence");
  state.model_sequence = integer();
  next_line("measurement_sequence");
  state.measurement_sequence = integer();
  next_line("camera");
  if (integer() == 1) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) X.matrix()(r, c) = number();
    state.X_world_last_camera = X;
  }
  next_line("next_instance_id");
  state.scene.next_instance_id = static_cast<InstanceId>(integer());
  next_line("objects");
  const std::uint64_t objects = integer();
  if (objects > 100000) fail("too many objects");
  for (std::uint64_t i = 0; i < objects; ++i) {
    next_line("object");
    ObjectHypothesis object;
    object.instance_id = static_cast<InstanceId>(integer());
    object.observations = static_cast<std::uint32_t>(integer());
    state.existence[object.instance_id] = number();
    const std::uint64_t components = integer();
    if (components > 1000) fail("too many components");
    for (std::uint64_t k = 0; k < components; ++k) {
      next_line("component");
      estimation::MixtureComponent c;
      c.class_id = static_cast<estimation::ClassId>(integer());
      c.weight = number();
      for (int j = 0; j < 6; ++j) c.gaussian.mean[j] = number();
      for (int r = 0; r < 6; ++r)
        for (int j = 0; j < 6; ++j) c.gaussian.covariance(r, j) = number();
      object.belief.components.push_back(c);
    }
    try {
      estimation::Validate(object.belief);
    } catch (const InvalidInput& e) {
      fail(e.what());
    }
    state.scene.objects.push_back(std::move(object));
  }
  next_line("end");
  return state;
}

void WriteFileAtomically(const std::string& path, const std::string& bytes, bool sync) {
  const std::string temp = path + ".tmp";
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (file == nullptr) throw std::runtime_error(temp + ": cannot be created");
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() && std::fflush(file) == 0 &&
                       (!sync || ::fsync(fileno(file)) == 0);
  if (std::fclose(file) != 0 || !written) {
    std::remove(temp.c_str());
    throw std::runtime_error(temp + ": write failed");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": rename from " + temp + " failed");
  }
}

}  // namespace nextview::scene_model
