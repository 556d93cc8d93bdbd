#include <gtest/gtest.h>

#include "common/config/config.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"

namespace nextview::sim {
namespace {

template <class C>
std::string LoadError(const std::string& yaml, const std::string& section) {
  try {
    (void)config::Load<C>(YAML::Load(yaml), section);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SimConfig, DefaultsAreTheDocumentedOnes) {
  const auto camera = config::Load<StereoCameraConfig>(YAML::Load("{}"), "camera");
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  const auto viewpoints = config::Load<ViewpointConfig>(YAML::Load("{}"), "viewpoints");
  EXPECT_EQ(viewpoints.count, 8);
  EXPECT_EQ(config::Load<RendererConfig>(YAML::Load("{}"), "renderer").platform, "auto");
  EXPECT_EQ(config::Load<SceneGeneratorConfig>(YAML::Load("{}"), "scenes").object_count, 6);
  EXPECT_FALSE(config::Describe<StereoCameraConfig>("camera").empty());
}

TEST(SimConfig, BadValuesNameTheField) {
  EXPECT_NE(LoadError<StereoCameraConfig>("camera: {fx: -3}", "camera").find("camera.fx"), std::string::npos);
  EXPECT_NE(LoadError<StereoCameraConfig>("camera: {near_m: 2, far_m: 1}", "camera").find("far_m"), std::string::npos);
  EXPECT_NE(LoadError<RendererConfig>("renderer: {platform: x11}", "renderer").find("renderer.platform"),
            std::string::npos);
  EXPECT_NE(LoadError<ViewpointConfig>("viewpoints: {count: 0}", "viewpoints").find("viewpoints.count"),
            std::string::npos);
  EXPECT_NE(
      LoadError<SceneGeneratorConfig>("scenes: {stack_probability: 2}", "scenes").find("scenes.stack_probability"),
      std::string::npos);
}

}  // namespace
}  // namespace nextview::sim
