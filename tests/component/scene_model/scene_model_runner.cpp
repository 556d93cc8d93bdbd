// Runs the scene_model node alone in this process (`scene_model_runner CONFIG.yaml`), as
// `nextview run scene_model --config CONFIG.yaml` does, for the restart test's child process.
#include <yaml-cpp/yaml.h>

#include <exception>
#include <iostream>

#include "common/component/runner.hpp"
#include "components/scene_model/node.hpp"

int main(int argc, char** argv) {
  using namespace nextview;
  component::BlockShutdownSignals();
  if (argc != 2) {
    std::cerr << "usage: scene_model_runner CONFIG.yaml\n";
    return 2;
  }
  try {
    component::Registry registry;
    registry.Add(component::MakeInfo<scene_model::SceneModelNode>("scene_model", "scene-model server"));
    component::RunOptions options;
    options.components = {"scene_model"};
    options.config_root = YAML::LoadFile(argv[1]);
    return component::RunComponents(registry, options);
  } catch (const std::exception& e) {
    std::cerr << "scene_model_runner: " << e.what() << "\n";
    return 1;
  }
}
