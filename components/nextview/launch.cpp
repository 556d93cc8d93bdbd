#include "components/nextview/launch.hpp"

#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "common/component/runner.hpp"
#include "common/config/config.hpp"
#include "common/dds/participant.hpp"
#include "components/nextview/children.hpp"
#include "components/nextview/profiles.hpp"
#include "components/nextview/registry.hpp"

namespace nextview::app {
namespace {

using config::ConfigError;

// How often the launcher looks for a signal and for a child that exited.
constexpr std::chrono::milliseconds kWatchPoll{100};

void CheckKeys(const YAML::Node& node, const std::string& where, const std::set<std::string>& allowed) {
  if (!node.IsMap()) throw ConfigError(where, "must be a map");
  for (const auto& entry : node) {
    const auto key = entry.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(where.empty() ? key : where + "." + key, "unknown key (known: " + list + ")");
    }
  }
}

template <class T>
T Scalar(const YAML::Node& node, const std::string& where) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where, "'" + YAML::Dump(node) + "' is not a valid value");
  }
}

}  // namespace

const LaunchHost* LaunchFile::Find(const std::string& host) const {
  for (const auto& h : hosts)
    if (h.name == host) return &h;
  return nullptr;
}

LaunchFile ParseLaunchFile(const YAML::Node& root, const std::string& source) {
  const auto field = [&](const std::string& path) { return source + ": " + path; };
  LaunchFile file;
  file.source = source;
  if (!root || !root.IsMap()) throw ConfigError(source, "a launch file is a YAML map with 'hosts'");
  CheckKeys(root, "", {"config", "discovery_server", "hosts", "profile"});
  if (root["profile"]) {
    file.profile = Scalar<std::string>(root["profile"], field("profile"));
    FindProfile(file.profile, field("profile"));
  }
  file.config = root["config"] ? YAML::Clone(root["config"]) : YAML::Node(YAML::NodeType::Map);
  if (!file.config.IsMap()) throw ConfigError(field("config"), "must be a map of config sections");

  const YAML::Node hosts = root["hosts"];
  if (!hosts || !hosts.IsMap() || hosts.size() == 0)
    throw ConfigError(field("hosts"), "must map host names to their part");
  std::map<std::string, std::string> host_of_component;
  for (const auto& entry : hosts) {
    LaunchHost host;
    host.name = entry.first.as<std::string>();
    const std::string where = "hosts." + host.name;
    CheckKeys(entry.second, field(where), {"components", "config", "compose"});
    const YAML::Node components = entry.second["components"];
    if (!components || !components.IsSequence() || components.size() == 0)
      throw ConfigError(field(where + ".components"), "must list at least one component");
    for (std::size_t i = 0; i < components.size(); ++i) {
      const auto name = Scalar<std::string>(components[i], field(where + ".components[" + std::to_string(i) + "]"));
      if (!AllComponents().Find(name)) {
        throw ConfigError(field(where + ".components[" + std::to_string(i) + "]"),
                          "unknown component '" + name + "'; known components: " + AllComponents().Names());
      }
      if (auto [it, fresh] = host_of_component.emplace(name, host.name); !fresh)
        throw ConfigError(field(where + ".components"), "'" + name + "' already runs on host " + it->second);
      host.components.push_back(name);
    }
    host.config = entry.second["config"] ? YAML::Clone(entry.second["config"]) : YAML::Node(YAML::NodeType::Map);
    if (!host.config.IsMap()) throw ConfigError(field(where + ".config"), "must be a map of config sections");
    if (entry.second["compose"]) host.compose = Scalar<bool>(entry.second["compose"], field(where + ".compose"));
    file.hosts.push_back(std::move(host));
  }

  if (const YAML::Node ds = root["discovery_server"]) {
    CheckKeys(ds, field("discovery_server"), {"host", "address", "port", "id", "command"});
    LaunchDiscoveryServer server;
    if (!ds["host"] || !ds["address"]) throw ConfigError(field("discovery_server"), "needs host and address");
    server.host = Scalar<std::string>(ds["host"], field("discovery_server.host"));
    server.address = Scalar<std::string>(ds["address"], field("discovery_server.address"));
    if (ds["port"]) server.port = Scalar<int>(ds["port"], field("discovery_server.port"));
    if (ds["id"]) server.id = Scalar<int>(ds["id"], field("discovery_server.id"));
    if (ds["command"])
      server.command = Scalar<std::vector<std::string>>(ds["command"], field("discovery_server.command"));
    if (server.port < 1 || server.port > 65535)
      throw ConfigError(field("discovery_server.port"), "must be in [1, 65535]");
    if (server.id < 0 || server.id > 255) throw ConfigError(field("discovery_server.id"), "must be in [0, 255]");
    if (server.command.empty()) throw ConfigError(field("discovery_server.command"), "must name a program");
    if (!file.Find(server.host))
      throw ConfigError(field("discovery_server.host"), "'" + server.host + "' is not one of the hosts");
    file.discovery_server = server;
  }
  return file;
}

LaunchFile LoadLaunchFile(const std::filesystem::path& file) {
  return ParseLaunchFile(config::LoadFile(file.string()), file.string());
}

std::vector<LaunchProcess> PlanLaunch(const LaunchFile& file, const std::string& host_name,
                                      const std::vector<std::string>& overrides,
                                      const std::filesystem::path& config_dir, const std::string& self) {
  const LaunchHost* host = file.Find(host_name);
  if (!host) {
    std::string names;
    for (const auto& h : file.hosts) names += (names.empty() ? "" : ", ") + h.name;
    throw ConfigError("--host", "'" + host_name + "' is not a host of " + file.source + " (hosts: " + names + ")");
  }
  YAML::Node config = WithProfile(file.profile, MergedConfig(file.config, host->config));
  for (const auto& assignment : overrides) config::ApplyOverride(config, assignment);
  std::string servers;
  if (const auto& ds = file.discovery_server) {
    // The n-th entry is the server with id n (as ROS_DISCOVERY_SERVER counts them).
    servers = std::string(static_cast<std::size_t>(ds->id), ';') + ds->address + ":" + std::to_string(ds->port);
    if (!(config["dds"] && config["dds"]["discovery_servers"]))
      config::ApplyOverride(config, "dds.discovery_servers=" + servers);
  }
  // The config is checked here, before anything starts.
  const auto dds_config = config::Load<dds::DdsConfig>(config, "dds");
  if (file.discovery_server && !dds_config.security_dir.empty()) {
    // Seen on Debian 12's Fast DDS 2.9.1: secured clients of a discovery server abort
    // (SecurityManager::encode_rtps_message assertion) or never match; eProsima added
    // secure discovery-server traffic in 2.10.
    throw ConfigError(file.source + ": discovery_server",
                      "cannot be combined with dds.security_dir: Fast DDS 2.9 does not secure discovery-server "
                      "traffic (2.10 does); use simple discovery for a secured system (see "
                      "deploy/launch/three-hosts-secure.yaml)");
  }

  std::vector<LaunchProcess> processes;
  if (const auto& ds = file.discovery_server; ds && ds->host == host_name) {
    LaunchProcess server{"discovery_server", ds->command, YAML::Node(), {}};
    for (const auto& a : {std::string("-i"), std::to_string(ds->id), std::string("-l"), ds->address, std::string("-p"),
                          std::to_string(ds->port)})
      server.argv.push_back(a);
    processes.push_back(server);
  }

  std::vector<std::vector<std::string>> groups;
  if (host->compose) {
    groups.push_back(host->components);
  } else {
    for (const auto& c : host->components) groups.push_back({c});
  }
  for (const auto& group : groups) {
    LaunchProcess process;
    for (const auto& c : group) process.name += (process.name.empty() ? "" : "+") + c;
    process.config = YAML::Clone(config);
    const auto path = config_dir / (process.name + ".yaml");
    process.files.emplace_back(path, "# written by nextview launch " + file.source + " --host " + host_name + "\n" +
                                         YAML::Dump(process.config) + "\n");
    process.argv = {self, "run"};
    for (const auto& c : group) process.argv.push_back(c);
    process.argv.push_back("--config");
    process.argv.push_back(path.string());
    processes.push_back(process);
  }
  return processes;
}

int RunLaunch(const LaunchOptions& options) {
  LaunchFile file = LoadLaunchFile(options.file);
  if (!options.profile.empty()) {
    FindProfile(options.profile);
    file.profile = options.profile;
  }
  std::filesystem::path config_dir = options.config_dir;
  if (config_dir.empty()) {
    config_dir = std::filesystem::temp_directory_path() /
                 fmt::format("nextview-launch-{}-{}", options.host, static_cast<long>(getpid()));
  }
  const auto processes = PlanLaunch(file, options.host, options.overrides, config_dir, SelfExecutable().string());
  if (options.dry_run) {
    for (const auto& p : processes) {
      std::string line;
      for (const auto& a : p.argv) line += (line.empty() ? "" : " ") + a;
      std::cout << p.name << ": " << line << "\n";
      for (const auto& [path, text] : p.files) std::cout << "--- " << path.string() << "\n" << text << "\n";
    }
    return 0;
  }
  std::filesystem::create_directories(config_dir);
  for (const auto& p : processes) {
    for (const auto& [path, text] : p.files) {
      std::ofstream out(path, std::ios::trunc);
      out << text;
      if (!out) throw std::runtime_error("cannot write " + path.string());
    }
  }

  std::cerr << fmt::format("nextview launch: host {} of {}: starting {} processes\n", options.host,
                           options.file.string(), processes.size());
  std::vector<std::unique_ptr<ChildProcess>> children;
  for (const auto& p : processes) {
    children.push_back(std::make_unique<ChildProcess>(p.name, p.argv));
    std::cerr << fmt::format("nextview launch: {} started (pid {})\n", p.name, children.back()->pid());
  }
  int status = 0;
  while (true) {
    if (const int signal = component::WaitForShutdownSignal(kWatchPoll)) {
      std::cerr << fmt::format("nextview launch: {} received, stopping {}\n", signal == SIGINT ? "SIGINT" : "SIGTERM",
                               options.host);
      break;
    }
    const auto failed = std::find_if(children.begin(), children.end(), [](auto& c) { return c->Exited(); });
    if (failed != children.end()) {
      std::cerr << fmt::format("nextview launch: {} {}; stopping the rest of host {}\n", (*failed)->name(),
                               (*failed)->exit_text(), options.host);
      status = 1;
      break;
    }
  }
  StopAll(children);  // last started first: the discovery server goes last
  return status;
}

}  // namespace nextview::app
