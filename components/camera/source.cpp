#include "components/camera/source.hpp"

#include <cmath>
#include <stdexcept>

namespace nextview::camera {

Calibration LoadCalibration(const std::filesystem::path& path) {
  const YAML::Node file = config::LoadFile(path.string());
  YAML::Node root(YAML::NodeType::Map);
  root["calibration"] = file;
  try {
    return config::Load<Calibration>(root, "calibration");
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(path.string() + ": " + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
}

std::optional<std::string> CheckTargetPose(const Eigen::Vector3d& position, const Eigen::Vector4d& q,
                                           double tolerance) {
  if (!position.allFinite()) return "target position is not finite";
  if (!q.allFinite()) return "target orientation is not finite";
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > tolerance)
    return "target orientation is not a unit quaternion (norm " + std::to_string(norm) + ")";
  return std::nullopt;
}

namespace {

class SimSource final : public CameraSource {
 public:
  explicit SimSource(const SimSourceOptions& options) : options_(options) {
    sim::DatabaseOptions db_options;
    db_options.only_classes = options.database_classes;
    db_ = std::make_unique<sim::ObjectDatabase>(
        sim::BuildDatabase(options.database_seed, options.database_dir, db_options));
    scene_ = MakeScene(options.scene, *db_);
    const auto& c = options.camera;
    calibration_ = Calibration{c.width, c.height, c.fx, c.fy, c.cx, c.cy, c.baseline_m};
  }

  const Calibration& calibration() const override { return calibration_; }
  const sim::Scene* scene() const override { return &scene_; }
  void BeginThread() override {
    if (!renderer_) renderer_ = std::make_unique<sim::Renderer>(*db_, options_.renderer);
  }
  void EndThread() override { renderer_.reset(); }
  StereoImages Capture(const Eigen::Isometry3d& X_world_left_true) override {
    BeginThread();
    const std::uint64_t seed = sim::Mix64(options_.noise_seed + captures_++);
    auto frame = renderer_->RenderStereo(scene_, X_world_left_true, options_.camera, seed, /*ground_truth=*/false);
    return {std::move(frame.left.rgb), std::move(frame.right.rgb)};
  }

 private:
  static sim::Scene MakeScene(const std::string& text, const sim::ObjectDatabase& db) {
    try {
      return sim::SceneFromSpec(text, db);
    } catch (const std::exception& e) {
      throw config::ConfigError("scene", e.what());
    }
  }

  SimSourceOptions options_;
  std::unique_ptr<sim::ObjectDatabase> db_;
  sim::Scene scene_;
  Calibration calibration_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::uint64_t captures_{0};
};

}  // namespace

std::unique_ptr<CameraSource> MakeSimSource(const SimSourceOptions& options) {
  return std::make_unique<SimSource>(options);
}

}  // namespace nextview::camera
