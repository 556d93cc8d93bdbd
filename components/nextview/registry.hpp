#pragma once
/// @file
/// Every component the `nextview` executable can run; the one place that knows them all, and
/// so the one that shows their configuration.

#include <yaml-cpp/yaml.h>

#include <string>

#include "common/component/component.hpp"

namespace nextview::app {

/// The registry of all components, in the order `nextview run --list` shows them.
const component::Registry& AllComponents();

/// Every component's options, then world:, dds: and log:, each with the value `config_root` gives it
/// (loaded and checked as the component loads its section), its range and documentation: what
/// `nextview run --list` prints.
/// @throws config::ConfigError naming a bad value.
std::string DescribeConfig(const YAML::Node& config_root);

/// The same values as YAML, a map per component, then dds and log: what `nextview config`
/// prints, and a file `--config` reads back to the same configuration.
/// @throws config::ConfigError naming a bad value.
YAML::Node EffectiveConfig(const YAML::Node& config_root);

}  // namespace nextview::app
