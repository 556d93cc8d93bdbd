#include "common/config/config.hpp"

#include <filesystem>

#include "common/config/viewpoint_id.hpp"

namespace nextview::config {

YAML::Node LoadFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw ConfigError("--config", "file '" + path + "' does not exist");
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsNull() && !root.IsMap()) throw ConfigError("--config", "'" + path + "' must hold a map of sections");
    return root.IsNull() ? YAML::Node(YAML::NodeType::Map) : root;
  } catch (const YAML::Exception& e) {
    throw ConfigError("--config", "'" + path + "' is not valid YAML: " + e.what());
  }
}

void ApplyOverride(YAML::Node& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set", "'" + assignment + "' is not of the form section.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (key.find('.') == std::string::npos)
    throw ConfigError("--set", "'" + key + "' needs a section, as in camera.fps=10");
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(key, "value '" + text + "' is not valid YAML: " + e.what());
  }
  if (!root || !root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node current = root;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError("--set", "'" + key + "' has an empty part");
    if (dot == std::string::npos) {
      current[part] = value;
      return;
    }
    if (!current[part] || !current[part].IsMap()) current[part] = YAML::Node(YAML::NodeType::Map);
    // yaml-cpp: assignment copies values; reset() rebinds the handle to the child.
    current.reset(current[part]);
    start = dot + 1;
  }
}

std::uint32_t ParseViewpointId(const std::string& text, const std::string& field) {
  std::size_t used = 0;
  long long id = -1;
  try {
    id = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || id < 1 || static_cast<std::uint64_t>(id) > kMaxViewpointId)
    throw ConfigError(field, "'" + text + "' is not a viewpoint id (an integer >= 1)");
  return static_cast<std::uint32_t>(id);
}

}  // namespace nextview::config
