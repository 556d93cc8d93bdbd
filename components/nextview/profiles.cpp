#include "components/nextview/profiles.hpp"

#include "common/config/config.hpp"

namespace nextview::app {

std::string Profile::Summary() const {
  const std::string line = text.substr(0, text.find('\n'));
  const std::string prefix = "# " + name + ": ";
  return line.starts_with(prefix) ? line.substr(prefix.size()) : line;
}

std::string ProfileNames() {
  std::string names;
  for (const auto& profile : Profiles()) names += (names.empty() ? "" : ", ") + profile.name;
  return names;
}

const Profile& FindProfile(const std::string& name, const std::string& where) {
  for (const auto& profile : Profiles())
    if (profile.name == name) return profile;
  throw config::ConfigError(where, "unknown profile '" + name + "'; known profiles: " + ProfileNames());
}

YAML::Node ParseProfile(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(source, std::string("not valid YAML: ") + e.what());
  }
  if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw config::ConfigError(source, "a profile must hold a map of config sections");
  return root;
}

YAML::Node MergedConfig(const YAML::Node& base, const YAML::Node& over) {
  if (!over || over.IsNull()) return YAML::Clone(base);
  if (!base || !base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node result = YAML::Clone(base);
  for (const auto& entry : over) {
    const auto key = entry.first.as<std::string>();
    result[key] = MergedConfig(result[key], entry.second);
  }
  return result;
}

YAML::Node WithProfile(const std::string& profile, const YAML::Node& config_root) {
  if (profile.empty()) return YAML::Clone(config_root);
  const Profile& found = FindProfile(profile);
  return MergedConfig(ParseProfile(found.text, found.source), config_root);
}

YAML::Node BuildConfig(const ConfigLayers& layers) {
  YAML::Node root = WithProfile(layers.profile,
                                layers.file.empty() ? YAML::Node(YAML::NodeType::Map) : config::LoadFile(layers.file));
  for (const auto& assignment : layers.overrides) config::ApplyOverride(root, assignment);
  return root;
}

}  // namespace nextview::app
