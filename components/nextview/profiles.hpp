#pragma once
/// @file
/// Configuration profiles and layers. A profile is a configuration file shipped in
/// `deploy/config/` (`explore.yaml`, `paper.yaml`) and compiled into the executable, so an
/// installed `nextview` has them; it is the lowest layer of a command's configuration: the
/// profile, then `--config FILE` merged over it, then each `--set section.key=value`.

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace nextview::app {

/// One profile as shipped.
struct Profile {
  std::string name;    ///< "explore", what `--profile` takes
  std::string source;  ///< "deploy/config/explore.yaml", for messages
  std::string text;    ///< the file's text, comments included
  /// The file's first line without its "# <name>: " (what `nextview run --list` shows).
  [[nodiscard]] std::string Summary() const;
};

/// Every profile compiled in, in name order.
const std::vector<Profile>& Profiles();

/// The names of Profiles(), comma-separated (for messages).
std::string ProfileNames();

/// The profile called `name`.
/// @throws config::ConfigError naming `where` (the option or file field that named it) and
/// the known profiles, for an unknown name.
const Profile& FindProfile(const std::string& name, const std::string& where = "--profile");

/// A profile's text as a configuration tree (a map of sections).
/// @throws config::ConfigError naming `source` when the text is not YAML or not a map.
YAML::Node ParseProfile(const std::string& text, const std::string& source);

/// `over` merged into a copy of `base`: maps key by key, anything else replaced; a null or
/// absent `over` leaves `base` as it is.
YAML::Node MergedConfig(const YAML::Node& base, const YAML::Node& over);

/// Where a command's configuration comes from, lowest layer first.
struct ConfigLayers {
  std::string profile;                 ///< a name of Profiles(); empty: none
  std::string file;                    ///< `--config`; empty: none
  std::vector<std::string> overrides;  ///< each `--set`, in order
};

/// The profile, then the file merged over it, then each override.
/// @throws config::ConfigError for an unknown profile, a missing or malformed file or a bad
/// override, naming it.
YAML::Node BuildConfig(const ConfigLayers& layers);

/// The profile as the configuration's lowest layer under `config_root` (empty name: a copy of
/// `config_root`). @throws config::ConfigError for an unknown profile.
YAML::Node WithProfile(const std::string& profile, const YAML::Node& config_root);

}  // namespace nextview::app
