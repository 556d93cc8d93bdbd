#include "components/nextview/registry.hpp"

#include <fmt/format.h>

#include <functional>
#include <type_traits>
#include <vector>

#include "common/log/log.hpp"
#include "common/world/world.hpp"
#include "components/camera/camera.hpp"
#include "components/diagnostics/link_check.hpp"
#include "components/foxglove_bridge/bridge.hpp"
#include "components/planner/planner_node.hpp"
#include "components/recognizer/recognizer_node.hpp"
#include "components/robot_sim/robot_sim.hpp"
#include "components/scene_model/node.hpp"

namespace nextview::app {
namespace {

/// A config struct's fields as a YAML map, numbers in their shortest text that reads back
/// exactly (yaml-cpp writes 17 digits: 0.003 as 0.0030000000000000001).
class ExactYamlWriter {
 public:
  template <class T, class... Check>
  void operator()(const char* name, T& value, const char* /*doc*/, const Check&...) {
    if constexpr (std::is_floating_point_v<T>)
      node[name] = fmt::format("{}", value);
    else
      node[name] = value;
  }
  YAML::Node node{YAML::NodeType::Map};
};

/// One section of the configuration (a component's, dds or log), shown with the values a
/// configuration gives it.
struct Section {
  std::string name;
  std::function<std::string(const YAML::Node&)> describe;
  std::function<YAML::Node(const YAML::Node&)> effective;
};

template <class Config>
Section MakeSection(const std::string& name) {
  return {name,
          [name](const YAML::Node& root) {
            Config config = config::Load<Config>(root, name);
            config::Describer describer(name);
            config.Visit(describer);
            return describer.str();
          },
          [name](const YAML::Node& root) {
            Config config = config::Load<Config>(root, name);
            ExactYamlWriter writer;
            config.Visit(writer);
            return writer.node;
          }};
}

struct Entry {
  component::ComponentInfo info;
  Section section;
};

template <class C>
Entry MakeEntry(const std::string& name, std::string summary) {
  return {component::MakeInfo<C>(name, std::move(summary)), MakeSection<typename C::Config>(name)};
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries{
      MakeEntry<diagnostics::Ping>("ping",
                                   "link check: times round trips of image-sized samples through an echo component"),
      MakeEntry<diagnostics::Echo>("echo", "link check: sends every ping back"),
      MakeEntry<camera::Camera>(
          "camera", "stereo camera: sim renderer, PNG files or V4L2; images, camera_info and pose on camera/goto"),
      MakeEntry<robot_sim::RobotSim>(
          "robot_sim",
          "simulated robot carrying the camera: nextview/goal_pose -> moves with transition noise, tf, move_result"),
      MakeEntry<recognizer::RecognizerNode>(
          "recognizer", "SIFT stereo recognition: images -> measurements (class + 6D pose mixtures), point clouds"),
      MakeEntry<scene_model::SceneModelNode>(
          "scene_model",
          "the Bayes filter: measurements -> scene model, OctoMap of occluded space, markers, snapshots"),
      MakeEntry<planner::PlannerNode>(
          "planner", "next-best-view planner: expected entropy reduction against movement cost, parallel workers"),
      MakeEntry<foxglove::FoxgloveBridge>(
          "foxglove_bridge", "live view: every topic to Foxglove over its WebSocket protocol (ws://127.0.0.1:8765)")};
  return entries;
}

/// The sections every component reads besides its own.
const std::vector<Section>& SharedSections() {
  static const std::vector<Section> sections{MakeSection<world::WorldConfig>("world"),
                                             MakeSection<dds::DdsConfig>("dds"), MakeSection<log::LogConfig>("log")};
  return sections;
}

}  // namespace

const component::Registry& AllComponents() {
  static const component::Registry registry = [] {
    component::Registry r;
    for (const auto& entry : Entries()) r.Add(entry.info);
    return r;
  }();
  return registry;
}

std::string DescribeConfig(const YAML::Node& config_root) {
  std::string text;
  for (const auto& entry : Entries())
    text += entry.info.name + ": " + entry.info.summary + "\n" + entry.section.describe(config_root);
  for (const auto& section : SharedSections()) text += section.name + ":\n" + section.describe(config_root);
  return text;
}

YAML::Node EffectiveConfig(const YAML::Node& config_root) {
  YAML::Node root(YAML::NodeType::Map);
  for (const auto& entry : Entries()) root[entry.info.name] = entry.section.effective(config_root);
  for (const auto& section : SharedSections()) root[section.name] = section.effective(config_root);
  return root;
}

}  // namespace nextview::app
