#pragma once
/// @file
/// The simulated stereo camera's renderer: OpenGL ES 3 through EGL
/// without a window system (Mesa's surfaceless platform, llvmpipe on a CPU; the device
/// platform and the vendor driver on a GPU), drawing textured, lit, depth-tested objects on
/// the table into an off-screen framebuffer, with seeded pixel noise, and ground truth:
/// depth (metres along the optical axis) and instance ids.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/image.hpp"
#include "common/sim/scene.hpp"

namespace nextview::sim {

/// Instance id of pixels where nothing was hit.
inline constexpr std::uint32_t kNoInstance = 0;
/// Instance id of the table top. Object i of Scene::objects has id i + 1.
inline constexpr std::uint32_t kTableInstance = 0xFFFFFFFFu;

/// EGL/GLES could not be set up; the message says which Debian package is missing.
class RendererError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RendererConfig {
  /// EGL platform: auto (a GPU through EGL_EXT_platform_device if there is one, else
  /// surfaceless), surfaceless (Mesa; llvmpipe without a GPU), device (GPU only).
  std::string platform{"auto"};
  /// Print resolution of the table's wood texture (it repeats).
  double table_texture_px_per_m{500.0};
  std::uint64_t table_seed{7};
  /// Grey level of the background beyond the table.
  int background_grey{96};

  template <class V>
  void Visit(V& v) {
    v("platform", platform, "EGL platform", config::OneOf{{"auto", "surfaceless", "device"}});
    v("table_texture_px_per_m", table_texture_px_per_m, "table texture resolution (px/m)",
      config::Range<double>{50.0, 5000.0});
    v("table_seed", table_seed, "seed of the table texture", config::Range<std::uint64_t>{0, ~std::uint64_t{0}});
    v("background_grey", background_grey, "background grey level", config::Range<int>{0, 255});
  }
};

/// One rendered camera image with its ground truth.
struct RenderedView {
  ImageU8 rgb;           ///< width x height x 3, row 0 at the top
  ImageF32 depth_m;      ///< z in the optical frame (m); 0 where nothing was hit. Empty without ground truth.
  ImageU32 instance_id;  ///< kNoInstance, kTableInstance or object index + 1. Empty without ground truth.
  Eigen::Isometry3d X_world_camera{Eigen::Isometry3d::Identity()};
  CameraIntrinsics intrinsics;
};

struct StereoFrame {
  RenderedView left, right;  ///< right.X_world_camera = left's moved baseline_m along its x axis
};

/// Renders scenes of one object database. Owns an EGL context: use a Renderer from one
/// thread at a time (it makes its context current on each call).
class Renderer {
 public:
  /// @throws RendererError when EGL or OpenGL ES 3 is unavailable (names the package).
  explicit Renderer(const ObjectDatabase& db, const RendererConfig& config = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// One view from `X_world_camera` (optical frame). Same inputs and seed, same image.
  /// @pre every class of `scene` is in the database.
  RenderedView Render(const Scene& scene, const Eigen::Isometry3d& X_world_camera, const StereoCameraConfig& camera,
                      std::uint64_t noise_seed, bool ground_truth = true);
  /// Left view at `X_world_left`, right view baseline_m to its right; independent noise.
  StereoFrame RenderStereo(const Scene& scene, const Eigen::Isometry3d& X_world_left, const StereoCameraConfig& camera,
                           std::uint64_t noise_seed, bool ground_truth = true);

  /// GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  [[nodiscard]] std::string DeviceName() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::sim
