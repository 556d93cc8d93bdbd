#pragma once
/// @file
/// The camera component's core, without DDS: where stereo images come from (a CameraSource:
/// the simulated world, a folder of PNG pairs, or a V4L2 device through OpenCV), the
/// calibration they carry, and the motion model of the simulated robot.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/image.hpp"
#include "common/sim/motion_noise.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/rng.hpp"
#include "common/sim/scene.hpp"

namespace nextview::camera {

/// A rectified stereo pair (or a mono camera): pinhole intrinsics shared by both cameras,
/// no distortion, the right camera `baseline_m` along the left one's x axis. Also the format
/// of the calibration YAML of the `files` and `v4l2` sources (README.md).
struct Calibration {
  int width{640};
  int height{480};
  double fx{525.0};
  double fy{525.0};
  double cx{319.5};
  double cy{239.5};
  double baseline_m{0.12};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("width", width, "image width (px)", Range<int>{1, 16384});
    v("height", height, "image height (px)", Range<int>{1, 16384});
    v("fx", fx, "focal length x (px)", Range<double>{1e-3, 1e6});
    v("fy", fy, "focal length y (px)", Range<double>{1e-3, 1e6});
    v("cx", cx, "principal point x (px)", Range<double>{-1e5, 1e5});
    v("cy", cy, "principal point y (px)", Range<double>{-1e5, 1e5});
    v("baseline_m", baseline_m, "stereo baseline (m); 0 for a mono camera", Range<double>{0.0, 10.0});
  }
};

/// Reads a calibration YAML file (the keys of Calibration, all optional).
/// @throws config::ConfigError naming the file and the field.
Calibration LoadCalibration(const std::filesystem::path& path);

/// One capture: the left image and, for a stereo source, the right one (empty for mono).
struct StereoImages {
  sim::ImageU8 left;   ///< RGB, row 0 at the top
  sim::ImageU8 right;  ///< RGB; empty for a mono source
};

/// Where images come from. Every call but the constructor comes from the component's loop
/// thread (BeginThread first, EndThread last), so implementations need no locks.
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  [[nodiscard]] virtual const Calibration& calibration() const = 0;
  [[nodiscard]] virtual bool stereo() const { return true; }
  /// The simulated scene (ground truth), or nullptr for real sources.
  [[nodiscard]] virtual const sim::Scene* scene() const { return nullptr; }
  /// Called on the capturing thread before the first Capture (e.g. to create a GL context).
  virtual void BeginThread() {}
  /// Called on the capturing thread after the last Capture.
  virtual void EndThread() {}
  /// Takes one capture. `X_world_left_true` is where the (left) camera really is; only the
  /// simulation uses it. @throws std::runtime_error when the device fails.
  virtual StereoImages Capture(const Eigen::Isometry3d& X_world_left_true) = 0;
};

/// Options of the simulated source.
struct SimSourceOptions {
  std::filesystem::path database_dir;
  std::uint64_t database_seed{2010};
  std::vector<std::string> database_classes;  ///< empty: the whole catalogue
  /// kitchen-fig4, random:<seed>:<n>, or a scene YAML file.
  std::string scene{"kitchen-fig4"};
  sim::StereoCameraConfig camera;
  sim::RendererConfig renderer;
  std::uint64_t noise_seed{1};
};

/// The simulated world: builds (or loads from the cache) the object database and the scene
/// at construction; the renderer is created in BeginThread on the capturing thread.
/// @throws config::ConfigError for a bad scene text (field "scene"), sim::DatabaseError.
std::unique_ptr<CameraSource> MakeSimSource(const SimSourceOptions& options);

/// A folder of PNG pairs: `<dir>/calibration.yaml` and `<name>_left.png` + `<name>_right.png`
/// (or only `<name>_left.png` files for mono), taken in name order, one pair per capture,
/// starting over after the last when `loop`. @throws std::runtime_error when the folder has
/// no pair, a right image is missing, or a size disagrees with the calibration.
std::unique_ptr<CameraSource> MakeFilesSource(const std::filesystem::path& dir,
                                              const std::filesystem::path& calibration, bool loop);

/// A V4L2 camera through OpenCV: `device` is a path (/dev/video0) or an index; `side_by_side`
/// means one frame holds left | right, each calibration.width wide.
/// @throws std::runtime_error naming the device when it cannot be opened.
std::unique_ptr<CameraSource> MakeV4l2Source(const std::string& device, bool side_by_side,
                                             const Calibration& calibration);

/// Motion (transition) noise of DESIGN.md §3 / paper Eq. 14 (shared with the robot simulator).
using MotionNoise = sim::MotionNoise;

/// Why a commanded target pose cannot be used, or nullopt when it can: every value finite,
/// the quaternion (w, x, y, z) of unit norm within `tolerance`.
std::optional<std::string> CheckTargetPose(const Eigen::Vector3d& position, const Eigen::Vector4d& quaternion_wxyz,
                                           double tolerance = 1e-3);

}  // namespace nextview::camera
