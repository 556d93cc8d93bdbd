#pragma once
/// @file
/// `nextview launch FILE --host NAME`: one launch description (YAML) says which components
/// run on which host; each host starts its own part. Every component becomes a `nextview run
/// <name>` child process of its own (its own DDS participant, so its own security identity),
/// and the host named by `discovery_server.host` also runs the Fast DDS discovery server
/// (`fastdds discovery`, Debian's fastdds-tools). The launcher stops everything on
/// SIGINT/SIGTERM, and stops everything with status 1 when one child exits on its own (a
/// supervisor such as systemd restarts the host's part).
///
///     profile: explore        # optional: deploy/config/explore.yaml under everything below
///     config:                 # every component, every host (sections as in --config)
///       dds: {participant_profile: nextview_udp}
///     discovery_server: {host: perception, address: 10.77.0.2, port: 11811, id: 0}
///     hosts:
///       sensor:     {components: [camera]}
///       perception: {components: [recognizer, scene_model], config: {recognizer: {...}}}
///       planning:   {components: [planner]}

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace nextview::app {

struct LaunchHost {
  std::string name;
  std::vector<std::string> components;
  /// Merged over the file's common config for this host's components.
  YAML::Node config;
  /// All components in one process (one participant: faster, but one security identity).
  bool compose{false};
};

struct LaunchDiscoveryServer {
  std::string host;
  std::string address;
  int port{11811};
  int id{0};
  /// The server program and its arguments before -i/-l/-p.
  std::vector<std::string> command{"fastdds", "discovery"};
};

struct LaunchFile {
  std::string source;  ///< the file, for messages
  /// The profile (app::Profiles()) under the file's config; empty: none.
  std::string profile;
  YAML::Node config;
  std::optional<LaunchDiscoveryServer> discovery_server;
  std::vector<LaunchHost> hosts;

  const LaunchHost* Find(const std::string& host) const;
};

/// Parses and checks a launch description: known keys only, hosts with known components,
/// no component on two hosts, the discovery server's host among the hosts.
/// @throws config::ConfigError naming the file and the field.
LaunchFile ParseLaunchFile(const YAML::Node& root, const std::string& source);
LaunchFile LoadLaunchFile(const std::filesystem::path& file);

/// One process a host starts.
struct LaunchProcess {
  std::string name;               ///< "camera", "recognizer+scene_model", "discovery_server"
  std::vector<std::string> argv;  ///< argv[0] is the program
  YAML::Node config;              ///< the config it runs with (null for the discovery server)
  /// Files to write before it starts (its config).
  std::vector<std::pair<std::filesystem::path, std::string>> files;
};

/// What `host` starts: the discovery server first (when it is here), then its components,
/// each with the file's profile, its config, the host's config and `overrides` (`--set`,
/// last wins);
/// dds.discovery_servers points at the discovery server unless the config sets it. A
/// discovery server together with dds.security_dir is refused (Fast DDS 2.9 cannot secure it).
/// `config_dir` is where the children's config files will be.
/// @throws config::ConfigError for an unknown host or a bad override.
std::vector<LaunchProcess> PlanLaunch(const LaunchFile& file, const std::string& host,
                                      const std::vector<std::string>& overrides,
                                      const std::filesystem::path& config_dir, const std::string& self);

struct LaunchOptions {
  std::filesystem::path file;
  std::string host;
  std::vector<std::string> overrides;
  /// The profile in place of the file's `profile:`; empty: the file's.
  std::string profile;
  /// Print what would start and exit.
  bool dry_run{false};
  /// Where the children's config files go; empty: a fresh folder under the temp dir.
  std::filesystem::path config_dir;
};

/// @return 0 after a clean stop on a signal, 1 when a child failed.
int RunLaunch(const LaunchOptions& options);

}  // namespace nextview::app
