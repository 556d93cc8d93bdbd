// nextview: the one executable. Parses the command line and composes the components.
// Exit status: 0 success, 1 runtime failure, 2 bad command line or configuration.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <thread>

#include "common/component/robot_contract.hpp"
#include "common/component/runner.hpp"
#include "common/dds/discovery.hpp"
#include "common/dds/endpoint.hpp"
#include "common/sim/database.hpp"
#include "common/world/world.hpp"
#include "components/nextview/children.hpp"
#include "components/nextview/demo.hpp"
#include "components/nextview/eval.hpp"
#include "components/nextview/launch.hpp"
#include "components/nextview/profiles.hpp"
#include "components/nextview/registry.hpp"
#include "components/recognizer/calibrate.hpp"
#include "components/recorder/recorder.hpp"
#include "std_msgs/msg/Empty.h"

namespace {

namespace app = nextview::app;
namespace config = nextview::config;
using nextview::component::UsageError;
using nextview::config::ConfigError;

// How often a command that waits for its worker looks for SIGINT/SIGTERM.
constexpr std::chrono::milliseconds kSignalPoll{50};
// How often the signal watcher of demo and eval looks (it only ends the process).
constexpr std::chrono::seconds kSignalWatch{1};
const std::vector<std::string> kStrategies = {"greedy", "random", "incremental", "lookahead"};

/// One subcommand: its parsed options' owner runs it with the configuration they name.
struct Command {
  CLI::App* cli;
  /// The configuration's layers (a command without config options has none).
  const app::ConfigLayers* layers;
  std::function<int(const YAML::Node&)> run;
};

/// The configuration of a command, and the log level it sets.
YAML::Node LoadConfig(const app::ConfigLayers* layers) {
  YAML::Node root = app::BuildConfig(layers ? *layers : app::ConfigLayers{});
  nextview::log::SetLevel(config::Load<nextview::log::LogConfig>(root, "log").level);
  return root;
}

void AddConfigOptions(CLI::App& command, app::ConfigLayers& layers) {
  command.add_option("-c,--config", layers.file,
                     "YAML config file (sections per component, plus world:, dds: and log:)");
  command.add_option("-s,--set", layers.overrides, "override one option: section.key=value (repeatable)")
      ->allow_extra_args(false);
}

/// "profile explore, then --config f.yaml, then 2 --set", or "every option at its default".
std::string LayersText(const app::ConfigLayers& layers) {
  std::vector<std::string> parts;
  if (!layers.profile.empty()) parts.push_back("profile " + layers.profile);
  if (!layers.file.empty()) parts.push_back("--config " + layers.file);
  if (!layers.overrides.empty()) parts.push_back(fmt::format("{} --set", layers.overrides.size()));
  return parts.empty() ? "every option at its default" : fmt::format("{}", fmt::join(parts, ", then "));
}

std::string ProfileList() {
  std::string text;
  for (const auto& profile : app::Profiles())
    text += fmt::format("  {:<12} {} ({})\n", profile.name, profile.Summary(), profile.source);
  return text;
}

/// --profile NAME (the lowest layer, under --config and --set); `what` says the default.
CLI::Option* AddProfileOption(CLI::App& command, std::string& profile, const std::string& what) {
  return command.add_option("--profile", profile,
                            "configuration profile under --config and --set: " + app::ProfileNames() + " (" + what +
                                "; nextview run --list shows them)");
}

/// --no-explore: the same as `--profile paper` (so that existing command lines work).
void AddNoExploreFlag(CLI::App& command, std::string& profile, CLI::Option* profile_option) {
  command
      .add_flag_callback(
          "--no-explore", [&profile] { profile = "paper"; },
          "the paper's planner only: no exploration of occluded space (the same as --profile paper)")
      ->excludes(profile_option);
}

std::string ComponentList() {
  std::string text;
  for (const auto& info : app::AllComponents().all()) text += fmt::format("  {:<12} {}\n", info.name, info.summary);
  return text;
}

/// main() blocks SIGINT/SIGTERM for every thread (the components' runner takes them with
/// sigtimedwait); commands that never wait for them would ignore Ctrl-C. This ends the
/// process at the first one, for commands that lose no more than the work in progress by
/// that (eval writes each run's files whole; the demo's components are threads of it).
void ExitOnShutdownSignal(std::string message) {
  std::thread([message = std::move(message)] {
    int signal = 0;
    while ((signal = nextview::component::WaitForShutdownSignal(kSignalWatch)) == 0) {
    }
    // Children (demo --processes) are in their own process groups, out of the terminal's
    // reach, and _Exit runs no destructor: stop them here, or they would outlive this exit.
    app::StopEveryChild();
    std::cerr << "\n" << message << "\n" << std::flush;
    std::_Exit(128 + signal);
  }).detach();
}

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(static_cast<long>(seconds * 1000));
}

// ---- run ----
struct RunArgs {
  std::vector<std::string> names;
  double duration_s{0};
  bool list{false};
  app::ConfigLayers layers;
};

int Run(const RunArgs& args, const YAML::Node& root) {
  if (args.list) {
    std::cout << "values: " << LayersText(args.layers) << "\n"
              << app::DescribeConfig(root) << "profiles (--profile NAME):\n"
              << ProfileList();
    return 0;
  }
  nextview::component::RunOptions options{args.names, root, std::nullopt};
  if (args.duration_s > 0) options.duration = Milliseconds(args.duration_s);
  return nextview::component::RunComponents(app::AllComponents(), options);
}

Command AddRun(CLI::App& cli, RunArgs& args) {
  auto* run = cli.add_subcommand("run", "run components in this process (one or several, composed)");
  run->add_option("components", args.names, "components to run");
  run->add_option("--duration-s", args.duration_s, "stop after this many seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--list", args.list,
                "list the components and their config options with the values they get here, and the profiles");
  AddProfileOption(*run, args.layers.profile, "default: none, every option at its default");
  AddConfigOptions(*run, args.layers);
  run->footer("components:\n" + ComponentList() + "profiles:\n" + ProfileList());
  return {run, &args.layers, [&args](const YAML::Node& root) { return Run(args, root); }};
}

// ---- config ----
int PrintConfig(const app::ConfigLayers& layers, const YAML::Node& root) {
  YAML::Emitter yaml;
  yaml.SetSeqFormat(YAML::Flow);  // lists on their option's line
  yaml << app::EffectiveConfig(root);
  std::cout << "# nextview config: every option as a command gets it (" << LayersText(layers) << ")\n"
            << yaml.c_str() << "\n";
  return 0;
}

Command AddConfig(CLI::App& cli, app::ConfigLayers& layers) {
  auto* command = cli.add_subcommand(
      "config", "print the effective configuration as YAML: every option of every component, as a command gets it");
  AddProfileOption(*command, layers.profile, "default: none");
  AddConfigOptions(*command, layers);
  return {command, &layers, [&layers](const YAML::Node& root) { return PrintConfig(layers, root); }};
}

// ---- launch ----
struct LaunchArgs {
  app::LaunchOptions options;
  std::string file, config_dir;
};

Command AddLaunch(CLI::App& cli, LaunchArgs& args) {
  auto* launch = cli.add_subcommand("launch", "start this host's part of a multi-host launch file (deploy/launch/)");
  launch->add_option("file", args.file, "launch description (YAML): hosts, their components, config")
      ->required()
      ->check(CLI::ExistingFile);
  launch->add_option("--host", args.options.host, "which host of the file this is")->required();
  launch->add_flag("--dry-run", args.options.dry_run, "print the processes and their config, start nothing");
  AddProfileOption(*launch, args.options.profile, "default: the file's profile:, else none");
  launch
      ->add_option("-s,--set", args.options.overrides,
                   "override one option for every component here: section.key=value")
      ->allow_extra_args(false);
  launch->add_option("--config-dir", args.config_dir, "where the children's config files go (default: a temp folder)");
  return {launch, nullptr, [&args](const YAML::Node&) {
            args.options.file = args.file;
            args.options.config_dir = args.config_dir;
            return app::RunLaunch(args.options);
          }};
}

// ---- topics ----
struct TopicsArgs {
  double wait_s{2.0};
  app::ConfigLayers layers;
};

int Topics(const TopicsArgs& args, const YAML::Node& root) {
  nextview::dds::TopicDiscovery discovery(config::Load<nextview::dds::DdsConfig>(root, "dds"));
  const auto found = discovery.CollectFor(Milliseconds(args.wait_s));
  for (const auto& t : found) {
    std::cout << fmt::format("{:<32} {:<44} writers {} readers {}\n", nextview::dds::ToRosTopicName(t.dds_name),
                             nextview::dds::ToRosTypeName(t.type_name), t.writers, t.readers);
  }
  if (found.empty()) std::cerr << "no topics discovered in " << args.wait_s << " s\n";
  return 0;
}

Command AddTopics(CLI::App& cli, TopicsArgs& args) {
  auto* topics = cli.add_subcommand("topics", "list the topics and types on the DDS domain");
  topics->add_option("--wait-s", args.wait_s, "how long to listen for discovery")->check(CLI::PositiveNumber);
  AddConfigOptions(*topics, args.layers);
  return {topics, &args.layers, [&args](const YAML::Node& root) { return Topics(args, root); }};
}

// ---- reset ----
struct ResetArgs {
  double wait_s{10.0};
  int components{1};
  app::ConfigLayers layers;
};

/// One std_msgs/Empty on nextview/reset, once the components' readers have been discovered.
int Reset(const ResetArgs& args, const YAML::Node& root) {
  nextview::dds::Participant participant(config::Load<nextview::dds::DdsConfig>(root, "dds"), "nextview_reset");
  nextview::dds::Writer<std_msgs::msg::Empty> writer(participant, nextview::component::kResetTopic);
  // Every component has a reader: wait for as many as asked, then a moment for any others.
  const auto wanted = static_cast<std::size_t>(args.components);
  if (!writer.WaitForMatched(wanted, Milliseconds(args.wait_s))) {
    std::cerr << "nextview reset: " << writer.Matched() << " of " << wanted << " components found on the domain within "
              << args.wait_s << " s\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  writer.Write(std_msgs::msg::Empty{});
  const bool acknowledged = writer.WaitForAcknowledgments(Milliseconds(args.wait_s));
  std::cout << fmt::format("nextview reset: sent to {} components{}\n", writer.Matched(),
                           acknowledged ? "" : " (not every one acknowledged it)");
  return acknowledged ? 0 : 1;
}

Command AddReset(CLI::App& cli, ResetArgs& args) {
  auto* reset = cli.add_subcommand(
      "reset", "start a new episode in every running component (nextview/reset): the next table, no restart");
  reset->add_option("--wait-s", args.wait_s, "longest wait for the components to be discovered")
      ->check(CLI::PositiveNumber);
  reset->add_option("--components", args.components, "wait until this many components are found")
      ->check(CLI::Range(1, 1000));
  AddConfigOptions(*reset, args.layers);
  return {reset, &args.layers, [&args](const YAML::Node& root) { return Reset(args, root); }};
}

// ---- demo ----
struct DemoArgs {
  app::DemoOptions options;
  app::ConfigLayers layers{app::DemoOptions{}.profile, {}, {}};
};

int Demo(DemoArgs& args, const YAML::Node& root) {
  args.options.config_root = root;
  args.options.profile = args.layers.profile;
  ExitOnShutdownSignal(
      "nextview demo: interrupted; the report folder holds what was written so far (a recording "
      "cut short lacks its MCAP footer)");
  return app::RunDemo(args.options);
}

Command AddDemo(CLI::App& cli, DemoArgs& args) {
  auto& o = args.options;
  auto* demo = cli.add_subcommand(
      "demo", "the main job: the perception loop (camera, recognizer, scene model, planner) on a simulated table");
  demo->add_option("--out", o.out_dir, "report folder (images, Fig. 5 plots, plan tables, steps.jsonl, demo.mcap)");
  demo->add_option("--scene", o.scene, "kitchen-fig4, random:<seed>:<objects>, or a scene YAML file");
  demo->add_option("--strategy", o.strategy, "viewpoint planner")->check(CLI::IsMember(kStrategies));
  demo->add_option("--max-steps", o.max_steps, "step limit")->check(CLI::Range(1, 100));
  demo->add_flag("--processes", o.processes, "each component in its own process (default: threads of one)");
  demo->add_flag("--robot", o.robot,
                 "the camera rides on the simulated robot (robot_sim): moves take time, the pose is measured on /tf");
  demo->add_flag("--attach", o.attach,
                 "start no components: drive and report a loop already running on the domain (nextview launch)");
  demo->add_option("--attach-timeout-s", o.attach_timeout_s, "with --attach: longest wait for the components")
      ->check(CLI::Range(1, 3600));
  demo->add_flag("!--no-record", o.record, "do not record the run into <out>/demo.mcap");
  demo->add_flag("!--no-view", o.view, "do not start the Foxglove bridge (the live view on ws://127.0.0.1:8765)");
  auto* profile = AddProfileOption(*demo, args.layers.profile, "default: explore, which explores occluded space");
  AddNoExploreFlag(*demo, args.layers.profile, profile);
  AddConfigOptions(*demo, args.layers);
  return {demo, &args.layers, [&args](const YAML::Node& root) { return Demo(args, root); }};
}

// ---- eval ----
struct EvalArgs {
  app::EvalOptions options;
  app::ConfigLayers layers{app::EvalOptions{}.profile, {}, {}};
};

int Eval(EvalArgs& args, const YAML::Node& root) {
  args.options.config_root = root;
  args.options.profile = args.layers.profile;
  ExitOnShutdownSignal(fmt::format(
      "nextview eval: interrupted; the finished runs are kept in {}/runs, the same command resumes from them",
      args.options.out_dir));
  return app::RunEval(args.options);
}

Command AddEval(CLI::App& cli, EvalArgs& args) {
  auto& o = args.options;
  auto* eval = cli.add_subcommand("eval", "compare viewpoint strategies on seeded random scenes (paper Figs. 6, 7)");
  eval->add_option("--scenes", o.scenes, "random scenes")->check(CLI::Range(1, 100000));
  eval->add_option("--max-objects", o.max_objects, "objects per scene: 1 to this")->check(CLI::Range(1, 30));
  eval->add_option("--seed", o.seed, "seed of the scenes");
  eval->add_option("--strategies", o.strategies, "strategies to compare")
      ->delimiter(',')
      ->check(CLI::IsMember(kStrategies));
  eval->add_option("--out", o.out_dir, "output folder (finished runs in it are kept: resumable)");
  eval->add_option("--jobs", o.jobs, "episodes at once, each on its own DDS domain")->check(CLI::Range(1, 32));
  eval->add_option("--max-steps", o.max_steps, "step limit per run")->check(CLI::Range(1, 100));
  auto* profile = AddProfileOption(*eval, args.layers.profile, "default: explore, which explores occluded space");
  AddNoExploreFlag(*eval, args.layers.profile, profile);
  AddConfigOptions(*eval, args.layers);
  return {eval, &args.layers, [&args](const YAML::Node& root) { return Eval(args, root); }};
}

// ---- calibrate ----
struct CalibrateArgs {
  nextview::recognizer::CalibrateOptions options;
  std::string model = options.model_out.string(), plot = options.plot_out.string(), db_dir;
};

int Calibrate(CalibrateArgs& args) {
  args.options.model_out = args.model;
  args.options.plot_out = args.plot;
  args.options.database_dir = args.db_dir;
  args.options.progress = [](int done, int total) {
    if (done % 20 == 0 || done == total) std::cerr << "calibrate: " << done << "/" << total << " views\n";
  };
  const auto report = nextview::recognizer::Calibrate(args.options);
  std::cout << fmt::format(
      "calibrated from {} views: {} of {} visible objects detected ({} gross errors left out) in {:.0f} s;\n"
      "97% translation ellipse in the camera x-z plane: {:.1f} x {:.1f} mm (semi-axes);\n"
      "model: {}\nplot: {}\n",
      report.views, report.detections, report.samples, report.gross_errors, report.seconds, report.ellipse_major_mm,
      report.ellipse_minor_mm, report.model_path.string(), report.plot_path.string());
  return 0;
}

Command AddCalibrate(CLI::App& cli, CalibrateArgs& args) {
  auto* calibrate = cli.add_subcommand(
      "calibrate", "fit the recognizer's measurement model from rendered views at known poses (paper V.B, Fig. 3)");
  calibrate->add_option("--views", args.options.views, "rendered views (at least 260)")->check(CLI::Range(260, 100000));
  calibrate->add_option("--seed", args.options.seed, "seed of the random views");
  calibrate->add_option("--model", args.model, "model file to write (the recognizer's and planner's model_file)");
  calibrate->add_option("--plot", args.plot, "PNG of the error cloud with its 97% ellipse (Fig. 3)");
  calibrate->add_option("--db-dir", args.db_dir, "object database folder; default: the cache");
  calibrate
      ->add_option("--jobs", args.options.workers,
                   "views rendered and recognised at once (each job loads the feature index, about 1 GB); "
                   "the model does not depend on it")
      ->check(CLI::Range(1, 64));
  return {calibrate, nullptr, [&args](const YAML::Node&) { return Calibrate(args); }};
}

// ---- record ----
struct RecordArgs {
  nextview::recorder::RecordOptions options;
  std::string compression = "zstd";
  double duration_s{0};
  app::ConfigLayers layers;
};

int Record(RecordArgs& args, const YAML::Node& root) {
  args.options.compression = nextview::recorder::ParseCompression(args.compression);
  nextview::recorder::Recorder recorder(config::Load<nextview::dds::DdsConfig>(root, "dds"), args.options);
  std::thread worker([&] { recorder.Run(); });
  const auto start = std::chrono::steady_clock::now();
  while (!nextview::component::WaitForShutdownSignal(kSignalPoll)) {
    if (args.duration_s > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(args.duration_s))
      break;
  }
  recorder.Stop();
  worker.join();
  for (const auto& [topic, count] : recorder.stats().messages_per_topic)
    std::cout << fmt::format("{:<32} {} messages\n", topic, count);
  std::cout << fmt::format("{} messages written to {}\n", recorder.stats().messages, args.options.output_path);
  return 0;
}

Command AddRecord(CLI::App& cli, RecordArgs& args) {
  auto* record = cli.add_subcommand("record", "record topics into an MCAP file (ROS 2 profile: ros2msg + cdr)");
  record->add_option("topics", args.options.topics, "ROS topic names; none: every topic of a known type");
  record->add_option("-o,--output", args.options.output_path, "MCAP file to write");
  record->add_option("--compression", args.compression, "chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  record->add_option("--chunk-size", args.options.chunk_size_bytes, "uncompressed bytes per chunk")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  record->add_option("--duration-s", args.duration_s, "stop after this many seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  AddConfigOptions(*record, args.layers);
  return {record, &args.layers, [&args](const YAML::Node& root) { return Record(args, root); }};
}

// ---- replay ----
struct ReplayArgs {
  nextview::recorder::ReplayOptions options;
  app::ConfigLayers layers;
};

int Replay(const ReplayArgs& args, const YAML::Node& root) {
  std::atomic<bool> stop{false};
  nextview::recorder::ReplayStats stats;
  std::exception_ptr failure;
  std::atomic<bool> done{false};
  std::thread worker([&] {
    try {
      stats = nextview::recorder::Replay(config::Load<nextview::dds::DdsConfig>(root, "dds"), args.options, stop);
    } catch (...) {
      failure = std::current_exception();
    }
    done = true;
  });
  while (!done && !nextview::component::WaitForShutdownSignal(kSignalPoll)) {
  }
  stop = true;
  worker.join();
  if (failure) std::rethrow_exception(failure);
  std::cout << fmt::format("{} messages published in {:.2f} s\n", stats.published, stats.duration_s);
  return 0;
}

Command AddReplay(CLI::App& cli, ReplayArgs& args) {
  auto& o = args.options;
  auto* replay = cli.add_subcommand("replay", "publish an MCAP recording again, with its original timing");
  replay->add_option("file", o.input_path, "MCAP file")->required()->check(CLI::ExistingFile);
  replay->add_option("--rate", o.rate, "playback speed factor")->check(CLI::PositiveNumber);
  replay->add_flag("--loop", o.loop, "start again at the end");
  replay
      ->add_option("--clock", o.clock_hz,
                   "also publish the recording's time on /clock (rosgraph_msgs/Clock) this often (Hz), as "
                   "`ros2 bag play --clock`; the Foxglove bridge with use_sim_time shows it as Foxglove's time")
      ->check(CLI::Range(1.0, 1000.0));
  replay->add_option("--topics", o.topics, "only these ROS topics (repeatable)")->allow_extra_args(false);
  replay->add_option("--start-offset-s", o.start_offset_s, "skip this much of the recording's start")
      ->check(CLI::NonNegativeNumber);
  replay->add_option("--wait-for-readers-s", o.wait_for_readers_s, "wait up to this long for readers before playing")
      ->check(CLI::NonNegativeNumber);
  AddConfigOptions(*replay, args.layers);
  return {replay, &args.layers, [&args](const YAML::Node& root) { return Replay(args, root); }};
}

// ---- db build ----
struct DbArgs {
  std::string dir;
  std::uint64_t seed = nextview::sim::kDefaultDatabaseSeed;
};

int BuildDb(const DbArgs& args) {
  const std::filesystem::path dir =
      args.dir.empty() ? nextview::sim::DefaultDatabaseDir() : std::filesystem::path(args.dir);
  bool cached = false;
  const auto start = std::chrono::steady_clock::now();
  const auto database = nextview::sim::BuildDatabase(args.seed, dir, {}, &cached);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << fmt::format("{} {} classes in {} ({:.1f} s), content hash {:016x}\n", cached ? "found" : "built",
                           database.classes().size(), dir.string(), seconds, database.content_hash());
  return 0;
}

Command AddDb(CLI::App& cli, DbArgs& args) {
  auto* db = cli.add_subcommand("db", "the object database of the simulated world");
  auto* build = db->add_subcommand("build", "build the 100-class database (or find it cached) and say what it holds");
  db->require_subcommand(1);
  build->add_option("--dir", args.dir, "cache folder; default: $XDG_CACHE_HOME/nextview/db or ~/.cache/nextview/db");
  build->add_option("--seed", args.seed, "seed the prints and feature models are drawn from");
  return {build, nullptr, [&args](const YAML::Node&) { return BuildDb(args); }};
}

// ---- viewpoints ring | check ----
struct ViewpointsRingArgs {
  /// The flags' values; only those given override the configuration's world.ring_*.
  nextview::sim::ViewpointConfig ring;
  std::vector<std::pair<CLI::Option*, const char*>> flags;  // flag, its world.ring_* key
  std::string out;
  app::ConfigLayers layers;
};

int ViewpointsRing(const ViewpointsRingArgs& args, const YAML::Node& root) {
  // The flags go in as world.ring_* overrides, so they are range-checked as the option is.
  YAML::Node config = YAML::Clone(root);
  const auto& ring = args.ring;
  const std::map<std::string, YAML::Node> given_values{
      {"ring_count", YAML::Node(ring.count)},
      {"ring_radius_m", YAML::Node(ring.radius_m)},
      {"ring_height_m", YAML::Node(ring.height_m)},
      {"ring_target_z_m", YAML::Node(ring.target_z_m)},
      {"ring_first_azimuth_rad", YAML::Node(ring.first_azimuth_rad)},
      {"ring_rings", YAML::Node(ring.rings)},
      {"ring_ring_height_step_m", YAML::Node(ring.ring_height_step_m)}};
  for (const auto& [flag, key] : args.flags)
    if (flag->count() > 0) config["world"][key] = given_values.at(key);
  const auto world = nextview::world::LoadWorld(config);
  const auto set = nextview::world::RingViewpoints(world.ring, world.TableTopCenter());
  nextview::world::WriteViewpointsFile(args.out, set);
  const Eigen::Vector3d center = world.TableTopCenter();
  std::cout << fmt::format(
      "{}: {} viewpoints ({} ring(s) of {}, radius {} m, {} m above the table top at ({}, {}, {}))\n", args.out,
      set.viewpoints.size(), world.ring.rings, world.ring.count, world.ring.radius_m, world.ring.height_m, center.x(),
      center.y(), center.z());
  return 0;
}

int ViewpointsCheck(const std::string& file) {
  const auto set = nextview::world::ReadViewpointsFile(file);
  const auto unreachable = std::count_if(set.viewpoints.begin(), set.viewpoints.end(),
                                         [](const nextview::world::Viewpoint& vp) { return !vp.reachable; });
  std::vector<std::string> ids;
  for (const auto& vp : set.viewpoints) ids.push_back(std::to_string(vp.id));
  std::cout << fmt::format(
      "{}: {} viewpoints (ids {}), {} unreachable, {}\n", file, set.viewpoints.size(), fmt::join(ids, " "), unreachable,
      set.travel_cost ? "with travel costs" : "no travel costs (the planner's angle and distance)");
  return 0;
}

CLI::App* AddViewpoints(CLI::App& cli) {
  auto* viewpoints = cli.add_subcommand("viewpoints", "viewpoints files: write the ring as one, check one");
  viewpoints->require_subcommand(1);
  return viewpoints;
}

Command AddViewpointsRing(CLI::App& viewpoints, ViewpointsRingArgs& args) {
  auto* ring = viewpoints.add_subcommand(
      "ring", "write the ring of viewpoints (world.ring_*, around the workspace's table-top centre) as a file");
  const auto flag = [&](const char* name, auto& value, const char* key, const char* doc) {
    args.flags.emplace_back(ring->add_option(name, value, doc), key);
  };
  flag("--count", args.ring.count, "ring_count", "viewpoints per ring (default: world.ring_count)");
  flag("--radius-m", args.ring.radius_m, "ring_radius_m", "distance from the table-top centre (m)");
  flag("--height-m", args.ring.height_m, "ring_height_m", "camera height above the table top (m)");
  flag("--target-z-m", args.ring.target_z_m, "ring_target_z_m", "height of the point looked at (m)");
  flag("--first-azimuth-rad", args.ring.first_azimuth_rad, "ring_first_azimuth_rad", "azimuth of viewpoint 1");
  flag("--rings", args.ring.rings, "ring_rings", "number of rings");
  flag("--ring-height-step-m", args.ring.ring_height_step_m, "ring_ring_height_step_m", "height between rings (m)");
  ring->add_option("-o,--out", args.out, "viewpoints file to write")->required();
  AddConfigOptions(*ring, args.layers);
  return {ring, &args.layers, [&args](const YAML::Node& root) { return ViewpointsRing(args, root); }};
}

Command AddViewpointsCheck(CLI::App& viewpoints, std::string& file) {
  auto* check = viewpoints.add_subcommand("check", "read a viewpoints file and say what it holds, or what is wrong");
  check->add_option("file", file, "viewpoints file (YAML)")->required();
  return {check, nullptr, [&file](const YAML::Node&) { return ViewpointsCheck(file); }};
}

/// Runs the chosen command; errors become the exit status (2: bad configuration or usage).
int RunReportingErrors(const Command& command) {
  try {
    return command.run(LoadConfig(command.layers));
  } catch (const ConfigError& e) {
    std::cerr << "nextview: config error: " << e.what() << "\n";
    return 2;
  } catch (const nextview::recorder::McapError& e) {
    std::cerr << "nextview: " << e.what() << "\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << "nextview: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "nextview: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread exists, so every DDS thread inherits the mask (see runner.hpp).
  nextview::component::BlockShutdownSignals();

  CLI::App cli{"nextview: active perception on Fast DDS"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", "nextview 0.1.0");
  RunArgs run;
  LaunchArgs launch;
  TopicsArgs topics;
  ResetArgs reset;
  DemoArgs demo;
  EvalArgs eval;
  CalibrateArgs calibrate;
  RecordArgs record;
  ReplayArgs replay;
  DbArgs db;
  ViewpointsRingArgs viewpoints_ring;
  std::string viewpoints_file;
  app::ConfigLayers config_layers;
  CLI::App& viewpoints = *AddViewpoints(cli);
  const std::vector<Command> commands = {
      AddRun(cli, run),
      AddLaunch(cli, launch),
      AddTopics(cli, topics),
      AddDemo(cli, demo),
      AddEval(cli, eval),
      AddCalibrate(cli, calibrate),
      AddRecord(cli, record),
      AddReplay(cli, replay),
      AddDb(cli, db),
      AddConfig(cli, config_layers),
      AddReset(cli, reset),
      AddViewpointsRing(viewpoints, viewpoints_ring),
      AddViewpointsCheck(viewpoints, viewpoints_file),
  };

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line error exits 2, as bad config does.
    return cli.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& command : commands)
    if (*command.cli) return RunReportingErrors(command);
  return 0;
}
