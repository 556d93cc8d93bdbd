#pragma once
/// @file
/// A component's section, with every error naming the section: config::Load's range and key
/// errors already do ("planner.workers"), a Validate() error names the field alone
/// ("workers"), which a user cannot place among several components.

#include <string>

#include "common/config/config.hpp"

namespace nextview::config {

/// config::Load<C>(root, section), its Validate() errors prefixed with "section.".
/// @throws ConfigError naming section and field.
template <class C>
C LoadSection(const YAML::Node& root, const std::string& section) {
  try {
    return Load<C>(root, section);
  } catch (const ConfigError& e) {
    if (e.field().rfind(section + ".", 0) == 0) throw;
    throw ConfigError(section + "." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
}

}  // namespace nextview::config
