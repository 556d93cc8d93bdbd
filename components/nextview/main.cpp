// nextview: the one executable. Parses the command line and composes the components.
// Exit status: 0 success, 1 runtime failure, 2 bad command line or configuration.

#include "common/component/runner.hpp"
#include "common/dds/discovery.hpp"
#include "common/sim/database.hpp"
#include "components/nextview/children.hpp"
#include "components/nextview/demo.hpp"
#include "components/nextview/eval.hpp"
#include "components/nextview/launch.hpp"
#include "components/nextview/registry.hpp"
#include "components/recognizer/calibrate.hpp"
#include "components/recorder/recorder.hpp"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <thread>

namespace {

using nextview::component::UsageError;
using nextview::config::ConfigError;

/// --config FILE then every --set, in order.
YAML::Node BuildConfig(const std::string& config_file, const std::vector<std::string>& overrides) {
  YAML::Node root = config_file.empty() ? YAML::Node(YAML::NodeType::Map) : nextview::config::LoadFile(config_file);
  for (const auto& assignment : overrides) nextview::config::ApplyOverride(root, assignment);
  nextview::log::SetLevel(nextview::config::Load<nextview::log::LogConfig>(root, "log").level);
  return root;
}

void AddConfigOptions(CLI::App& command, std::string& config_file, std::vector<std::string>& overrides) {
  command.add_option("-c,--config", config_file, "YAML config file (sections per component, plus dds: and log:)");
  command.add_option("-s,--set", overrides, "override one option: section.key=value (repeatable)")
      ->allow_extra_args(false);
}

std::string ComponentList() {
  std::string text;
  for (const auto& info : nextview::app::AllComponents().all())
    text += fmt::format("  {:<12} {}\n", info.name, info.summary);
  return text;
}

/// main() blocks SIGINT/SIGTERM for every thread (the components' runner takes them with
/// sigtimedwait); commands that never wait for them would ignore Ctrl-C. This ends the
/// process at the first one, for commands that lose no more than the work in progress by
/// that (eval writes each run's files whole; the demo's components are threads of it).
void ExitOnShutdownSignal(std::string message) {
  std::thread([message = std::move(message)] {
    int signal = 0;
    while ((signal = nextview::component::WaitForShutdownSignal(std::chrono::seconds(1))) == 0) {
    }
    // Children (demo --processes) are in their own process groups, out of the terminal's
    // reach, and _Exit runs no destructor: stop them here, or they would outlive this exit.
    nextview::app::StopEveryChild();
    std::cerr << "\n" << message << "\n" << std::flush;
    std::_Exit(128 + signal);
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread exists, so every DDS thread inherits the mask (see runner.hpp).
  nextview::component::BlockShutdownSignals();

  CLI::App app{"nextview: active perception on Fast DDS"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "nextview 0.1.0");

  std::string config_file;
  std::vector<std::string> overrides;

  auto* run = app.add_subcommand("run", "run components in this process (one or several, composed)");
  std::vector<std::string> names;
  double duration_s = 0;
  bool list = false;
  run->add_option("components", names, "components to run");
  run->add_option("--duration-s", duration_s, "stop after this many seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--list", list, "list the components and their config options");
  AddConfigOptions(*run, config_file, overrides);
  run->footer("components:\n" + ComponentList());

  auto* launch = app.add_subcommand("launch", "start this host's part of a multi-host launch file (deploy/launch/)");
  nextview::app::LaunchOptions launch_options;
  std::string launch_file;
  launch->add_option("file", launch_file, "launch description (YAML): hosts, their components, config")
      ->required()
      ->check(CLI::ExistingFile);
  launch->add_option("--host", launch_options.host, "which host of the file this is")->required();
  launch->add_flag("--dry-run", launch_options.dry_run, "print the processes and their config, start nothing");
  launch
      ->add_option("-s,--set", launch_options.overrides,
                   "override one option for every component here: section.key=value")
      ->allow_extra_args(false);
  std::string launch_config_dir;
  launch->add_option("--config-dir", launch_config_dir,
                     "where the children's config files go (default: a temp folder)");

  auto* topics = app.add_subcommand("topics", "list the topics and types on the DDS domain");
  double wait_s = 2.0;
  topics->add_option("--wait-s", wait_s, "how long to listen for discovery")->check(CLI::PositiveNumber);
  AddConfigOptions(*topics, config_file, overrides);

  auto* demo = app.add_subcommand(
      "demo", "the main job: the perception loop (camera, recognizer, scene model, planner) on a simulated table");
  nextview::app::DemoOptions demo_options;
  demo->add_option("--out", demo_options.out_dir,
                   "report folder (images, Fig. 5 plots, plan tables, steps.jsonl, demo.mcap)");
  demo->add_option("--scene", demo_options.scene, "kitchen-fig4, random:<seed>:<objects>, or a scene YAML file");
  demo->add_option("--strategy", demo_options.strategy, "viewpoint planner")
      ->check(CLI::IsMember({"greedy", "random", "incremental", "lookahead"}));
  demo->add_option("--max-steps", demo_options.max_steps, "step limit")->check(CLI::Range(1, 100));
  demo->add_flag("--processes", demo_options.processes, "each component in its own process (default: threads of one)");
  demo->add_flag("--attach", demo_options.attach,
                 "start no components: drive and report a loop already running on the domain (nextview launch)");
  demo->add_option("--attach-timeout-s", demo_options.attach_timeout_s,
                   "with --attach: longest wait for the components")
      ->check(CLI::Range(1, 3600));
  demo->add_flag("!--no-record", demo_options.record, "do not record the run into <out>/demo.mcap");
  demo->add_flag("!--no-explore", demo_options.explore,
                 "the paper's planner only: no exploration of occluded space (beyond the paper, on by default)");
  AddConfigOptions(*demo, config_file, overrides);

  auto* eval = app.add_subcommand("eval", "compare viewpoint strategies on seeded random scenes (paper Figs. 6, 7)");
  nextview::app::EvalOptions eval_options;
  eval->add_option("--scenes", eval_options.scenes, "random scenes")->check(CLI::Range(1, 100000));
  eval->add_option("--max-objects", eval_options.max_objects, "objects per scene: 1 to this")->check(CLI::Range(1, 30));
  eval->add_option("--seed", eval_options.seed, "seed of the scenes");
  eval->add_option("--strategies", eval_options.strategies, "strategies to compare")
      ->delimiter(',')
      ->check(CLI::IsMember({"greedy", "random", "incremental", "lookahead"}));
  eval->add_option("--out", eval_options.out_dir, "output folder (finished runs in it are kept: resumable)");
  eval->add_option("--jobs", eval_options.jobs, "episodes at once, each on its own DDS domain")
      ->check(CLI::Range(1, 32));
  eval->add_option("--max-steps", eval_options.max_steps, "step limit per run")->check(CLI::Range(1, 100));
  eval->add_flag("!--no-explore", eval_options.explore,
                 "the paper's planner only: no exploration of occluded space (beyond the paper, on by default)");
  AddConfigOptions(*eval, config_file, overrides);

  auto* calibrate = app.add_subcommand(
      "calibrate", "fit the recognizer's measurement model from rendered views at known poses (paper V.B, Fig. 3)");
  nextview::recognizer::CalibrateOptions calibrate_options;
  std::string calibrate_model = calibrate_options.model_out.string(),
              calibrate_plot = calibrate_options.plot_out.string();
  std::string calibrate_db;
  calibrate->add_option("--views", calibrate_options.views, "rendered views (at least 260)")
      ->check(CLI::Range(260, 100000));
  calibrate->add_option("--seed", calibrate_options.seed, "seed of the random views");
  calibrate->add_option("--model", calibrate_model, "model file to write (the recognizer's and planner's model_file)");
  calibrate->add_option("--plot", calibrate_plot, "PNG of the error cloud with its 97% ellipse (Fig. 3)");
  calibrate->add_option("--db-dir", calibrate_db, "object database folder; default: the cache");
  calibrate
      ->add_option("--jobs", calibrate_options.workers,
                   "views rendered and recognised at once (each job loads the feature index, about 1 GB); "
                   "the model does not depend on it")
      ->check(CLI::Range(1, 64));

  auto* record = app.add_subcommand("record", "record topics into an MCAP file (ROS 2 profile: ros2msg + cdr)");
  nextview::recorder::RecordOptions record_options;
  std::string compression = "zstd";
  double record_duration_s = 0;
  record->add_option("topics", record_options.topics, "ROS topic names; none: every topic of a known type");
  record->add_option("-o,--output", record_options.output_path, "MCAP file to write");
  record->add_option("--compression", compression, "chunk compression")->check(CLI::IsMember({"zstd", "lz4", "none"}));
  record->add_option("--chunk-size", record_options.chunk_size_bytes, "uncompressed bytes per chunk")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  record->add_option("--duration-s", record_duration_s, "stop after this many seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  AddConfigOptions(*record, config_file, overrides);

  auto* replay = app.add_subcommand("replay", "publish an MCAP recording again, with its original timing");
  nextview::recorder::ReplayOptions replay_options;
  replay->add_option("file", replay_options.input_path, "MCAP file")->required()->check(CLI::ExistingFile);
  replay->add_option("--rate", replay_options.rate, "playback speed factor")->check(CLI::PositiveNumber);
  replay->add_flag("--loop", replay_options.loop, "start again at the end");
  replay->add_option("--topics", replay_options.topics, "only these ROS topics (repeatable)")->allow_extra_args(false);
  replay->add_option("--start-offset-s", replay_options.start_offset_s, "skip this much of the recording's start")
      ->check(CLI::NonNegativeNumber);
  replay
      ->add_option("--wait-for-readers-s", replay_options.wait_for_readers_s,
                   "wait up to this long for readers before playing")
      ->check(CLI::NonNegativeNumber);
  AddConfigOptions(*replay, config_file, overrides);

  auto* db = app.add_subcommand("db", "the object database of the simulated world");
  auto* db_build =
      db->add_subcommand("build", "build the 100-class database (or find it cached) and say what it holds");
  db->require_subcommand(1);
  std::string db_dir;
  std::uint64_t db_seed = nextview::sim::kDefaultDatabaseSeed;
  db_build->add_option("--dir", db_dir, "cache folder; default: $XDG_CACHE_HOME/nextview/db or ~/.cache/nextview/db");
  db_build->add_option("--seed", db_seed, "seed the prints and feature models are drawn from");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line error exits 2, as bad config does.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    const YAML::Node root = BuildConfig(config_file, overrides);
    if (*run) {
      if (list) {
        for (const auto& info : nextview::app::AllComponents().all())
          std::cout << info.name << ": " << info.summary << "\n" << info.describe_config();
        std::cout << "dds:\n" << nextview::config::Describe<nextview::dds::DdsConfig>("dds");
        std::cout << "log:\n" << nextview::config::Describe<nextview::log::LogConfig>("log");
        return 0;
      }
      nextview::component::RunOptions options{names, root, std::nullopt};
      if (duration_s > 0) options.duration = std::chrono::milliseconds(static_cast<long>(duration_s * 1000));
      return nextview::component::RunComponents(nextview::app::AllComponents(), options);
    }
    if (*launch) {
      launch_options.file = launch_file;
      launch_options.config_dir = launch_config_dir;
      return nextview::app::RunLaunch(launch_options);
    }
    if (*topics) {
      nextview::dds::TopicDiscovery discovery(nextview::config::Load<nextview::dds::DdsConfig>(root, "dds"));
      const auto found = discovery.CollectFor(std::chrono::milliseconds(static_cast<long>(wait_s * 1000)));
      for (const auto& t : found) {
        std::cout << fmt::format("{:<32} {:<44} writers {} readers {}\n", nextview::dds::ToRosTopicName(t.dds_name),
                                 nextview::dds::ToRosTypeName(t.type_name), t.writers, t.readers);
      }
      if (found.empty()) std::cerr << "no topics discovered in " << wait_s << " s\n";
      return 0;
    }
    if (*record) {
      record_options.compression = nextview::recorder::ParseCompression(compression);
      nextview::recorder::Recorder recorder(nextview::config::Load<nextview::dds::DdsConfig>(root, "dds"),
                                            record_options);
      std::thread worker([&] { recorder.Run(); });
      const auto start = std::chrono::steady_clock::now();
      while (!nextview::component::WaitForShutdownSignal(std::chrono::milliseconds(50))) {
        if (record_duration_s > 0 &&
            std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(record_duration_s))
          break;
      }
      recorder.Stop();
      worker.join();
      for (const auto& [topic, count] : recorder.stats().messages_per_topic)
        std::cout << fmt::format("{:<32} {} messages\n", topic, count);
      std::cout << fmt::format("{} messages written to {}\n", recorder.stats().messages, record_options.output_path);
      return 0;
    }
    if (*replay) {
      std::atomic<bool> stop{false};
      nextview::recorder::ReplayStats stats;
      std::exception_ptr failure;
      std::atomic<bool> done{false};
      std::thread worker([&] {
        try {
          stats = nextview::recorder::Replay(nextview::config::Load<nextview::dds::DdsConfig>(root, "dds"),
                                             replay_options, stop);
        } catch (...) {
          failure = std::current_exception();
        }
        done = true;
      });
      while (!done && !nextview::component::WaitForShutdownSignal(std::chrono::milliseconds(50))) {
      }
      stop = true;
      worker.join();
      if (failure) std::rethrow_exception(failure);
      std::cout << fmt::format("{} messages published in {:.2f} s\n", stats.published, stats.duration_s);
      return 0;
    }
    if (*db_build) {
      const std::filesystem::path dir =
          db_dir.empty() ? nextview::sim::DefaultDatabaseDir() : std::filesystem::path(db_dir);
      bool cached = false;
      const auto start = std::chrono::steady_clock::now();
      const auto database = nextview::sim::BuildDatabase(db_seed, dir, {}, &cached);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cout << fmt::format("{} {} classes in {} ({:.1f} s), content hash {:016x}\n", cached ? "found" : "built",
                               database.classes().size(), dir.string(), seconds, database.content_hash());
      return 0;
    }
    if (*calibrate) {
      calibrate_options.model_out = calibrate_model;
      calibrate_options.plot_out = calibrate_plot;
      calibrate_options.database_dir = calibrate_db;
      calibrate_options.progress = [](int done, int total) {
        if (done % 20 == 0 || done == total) std::cerr << "calibrate: " << done << "/" << total << " views\n";
      };
      const auto report = nextview::recognizer::Calibrate(calibrate_options);
      std::cout << fmt::format(
          "calibrated from {} views: {} of {} visible objects detected ({} gross errors left out) in {:.0f} s;\n"
          "97% translation ellipse in the camera x-z plane: {:.1f} x {:.1f} mm (semi-axes);\n"
          "model: {}\nplot: {}\n",
          report.views, report.detections, report.samples, report.gross_errors, report.seconds, report.ellipse_major_mm,
          report.ellipse_minor_mm, report.model_path.string(), report.plot_path.string());
      return 0;
    }
    if (*eval) {
      eval_options.config_root = root;
      ExitOnShutdownSignal(fmt::format(
          "nextview eval: interrupted; the finished runs are kept in {}/runs, the same command resumes from them",
          eval_options.out_dir));
      return nextview::app::RunEval(eval_options);
    }
    if (*demo) {
      demo_options.config_root = root;
      ExitOnShutdownSignal(
          "nextview demo: interrupted; the report folder holds what was written so far (a recording "
          "cut short lacks its MCAP footer)");
      return nextview::app::RunDemo(demo_options);
    }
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
  return 0;
}
