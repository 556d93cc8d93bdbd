#include "components/nextview/eval.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "common/config/config.hpp"
#include "common/dds/participant.hpp"
#include "common/sim/rng.hpp"
#include "components/nextview/episode.hpp"
#include "components/nextview/eval_records.hpp"
#include "components/nextview/eval_report.hpp"
#include "components/nextview/eval_settings.hpp"
#include "components/recognizer/recognizer_node.hpp"

namespace nextview::app {
namespace {

using Clock = std::chrono::steady_clock;

// The scenes' seeds: Weyl steps of the 64-bit golden ratio from the evaluation's seed, mixed.
constexpr std::uint64_t kSceneSeedStep = 0x9e3779b97f4a7c15ULL;
// Salt of a scene's object count ("obj"), drawn from its seed apart from the scene's own draws.
constexpr std::uint64_t kObjectCountSalt = 0x6f626aULL;
// A scene's text carries its seed modulo this prime: "random:<seed>:<objects>".
constexpr std::uint64_t kSceneSeedModulus = 1000000007ULL;
// Salt of a scene's episode seed ("5eed"): the planner's random policy and the camera's noise.
constexpr std::uint64_t kEpisodeSeedSalt = 0x5eedULL;
// The largest DDS domain id (dds.domain_id's range): job j runs on dds.domain_id + 1 + j.
constexpr int kMaxDomainId = 232;
constexpr int kProgressBarWidth = 30;

/// One run to make: a strategy on a scene.
struct Task {
  std::string strategy;
  int index;
};

/// The seed of scene `index`'s episodes, the same for every strategy (paired comparison).
std::uint64_t EpisodeSeed(std::uint64_t seed, int index) {
  return sim::Mix64(seed ^ (kEpisodeSeedSalt + static_cast<std::uint64_t>(index)));
}

/// @throws config::ConfigError when a job's domain would be above DDS's largest.
void CheckDomainsFit(int domain_id, int jobs) {
  if (domain_id + jobs > kMaxDomainId) {
    throw config::ConfigError(
        "dds.domain_id", fmt::format("{} + {} jobs: episodes run on domains {} to {}, above DDS's {}", domain_id, jobs,
                                     domain_id + 1, domain_id + jobs, kMaxDomainId));
  }
}

/// Every (scene, strategy) in that order: a finished run kept in `out` goes into `runs`, the
/// others (missing, damaged or failed) are to do.
std::vector<Task> ScheduleRuns(const EvalOptions& options, const std::filesystem::path& out, EvalRuns& runs) {
  std::vector<Task> todo;
  for (int i = 0; i < options.scenes; ++i) {
    for (const auto& strategy : options.strategies) {
      if (auto kept = LoadRun(RunFile(out, strategy, i)); kept && kept->failure.empty()) {
        runs[{strategy, i}] = *kept;
      } else {
        todo.push_back({strategy, i});
      }
    }
  }
  const std::size_t total = static_cast<std::size_t>(options.scenes) * options.strategies.size();
  std::cerr << fmt::format(
      "nextview eval: {} scenes x {} strategies = {} runs; {} kept from {}, {} to do, {} at once\n", options.scenes,
      options.strategies.size(), total, runs.size(), (out / "runs").string(), todo.size(), options.jobs);
  return todo;
}

/// The progress bar on stderr: one line redrawn on a terminal, a line per run otherwise.
class Progress {
 public:
  explicit Progress(std::size_t runs) : runs_(runs) {}
  void Show(std::size_t done, std::size_t failed) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(runs_ - done) : 0.0;
    const int filled = runs_ == 0 ? kProgressBarWidth : static_cast<int>(kProgressBarWidth * done / runs_);
    std::cerr << fmt::format("{}[{}{}] {}/{} runs ({} failed), elapsed {}, ETA {}{}", tty_ ? "\r" : "",
                             std::string(static_cast<std::size_t>(filled), '#'),
                             std::string(static_cast<std::size_t>(kProgressBarWidth - filled), '.'), done, runs_,
                             failed, DurationText(elapsed), DurationText(eta), tty_ ? "" : "\n")
              << std::flush;
  }
  void Finish() const {
    if (tty_) std::cerr << "\n";
  }
  [[nodiscard]] double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

 private:
  std::size_t runs_;
  Clock::time_point started_ = Clock::now();
  bool tty_ = isatty(STDERR_FILENO);
};

/// The episode of `task` for job `job`: on the job's own DDS domain and work folder, with the
/// scene's seeds. `config_mutex` guards options.config_root (yaml-cpp nodes are not safe to
/// read from two threads).
EpisodeOptions EpisodeOfTask(const EvalOptions& options, const Task& task, const std::string& scene, int job,
                             int base_domain_id, const std::filesystem::path& out, std::mutex& config_mutex) {
  EpisodeOptions episode;
  {
    std::lock_guard lock(config_mutex);
    episode.config_root = YAML::Clone(options.config_root);
  }
  if (!episode.config_root.IsMap()) episode.config_root = YAML::Node(YAML::NodeType::Map);
  episode.domain_id = base_domain_id + 1 + job;
  episode.scene = scene;
  episode.strategy = task.strategy;
  episode.max_steps = options.max_steps;
  episode.work_dir = out / "work" / fmt::format("job{}", job);
  const std::string seed = std::to_string(EpisodeSeed(options.seed, task.index));
  config::ApplyOverride(episode.config_root, "planner.seed=" + seed);
  config::ApplyOverride(episode.config_root, "camera.pixel_noise_seed=" + seed);
  config::ApplyOverride(episode.config_root, "camera.motion_noise_seed=" + seed);
  return episode;
}

/// Runs the tasks, `jobs` at once, each finished run saved (so that the evaluation resumes)
/// and added to `runs`.
EvalTally RunTasks(const EvalOptions& options, const std::filesystem::path& out, const dds::DdsConfig& dds_config,
                   const sim::ObjectDatabase& db, const std::vector<Task>& todo, EvalRuns& runs) {
  const Progress progress(todo.size());
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t done = 0, failed = 0;
  // Built once per machine (minutes): before the episodes, whose steps have deadlines.
  if (!todo.empty()) recognizer::RecognizerNode::PrepareCaches(options.config_root);
  progress.Show(done, failed);
  std::vector<std::thread> workers;
  for (int job = 0; job < std::max(1, options.jobs); ++job) {
    workers.emplace_back([&, job] {
      for (std::size_t t = next++; t < todo.size(); t = next++) {
        const Task task = todo[t];
        RunRecord r;
        r.strategy = task.strategy;
        r.index = task.index;
        r.scene = EvalScene(options.seed, task.index, options.max_objects);
        const EpisodeOptions episode = EpisodeOfTask(options, task, r.scene, job, dds_config.domain_id, out, mutex);
        try {
          RecordEpisode(RunEpisode(episode, db), options.max_steps, r);
        } catch (const std::exception& e) {
          r.failure = e.what();
        }
        SaveRun(RunFile(out, r.strategy, r.index), r);
        std::lock_guard lock(mutex);
        ++done;
        failed += !r.failure.empty();
        runs[{r.strategy, r.index}] = r;
        progress.Show(done, failed);
      }
    });
  }
  for (auto& w : workers) w.join();
  progress.Finish();
  return {todo.size(), failed, progress.elapsed_s()};
}

}  // namespace

std::string EvalScene(std::uint64_t seed, int index, int max_objects) {
  const std::uint64_t scene_seed = sim::Mix64(seed * kSceneSeedStep + static_cast<std::uint64_t>(index));
  const int objects =
      1 + static_cast<int>(sim::Mix64(scene_seed ^ kObjectCountSalt) % static_cast<std::uint64_t>(max_objects));
  return fmt::format("random:{}:{}", scene_seed % kSceneSeedModulus, objects);
}

int RunEval(const EvalOptions& options) {
  const std::filesystem::path out = options.out_dir;
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");
  CheckDomainsFit(dds_config.domain_id, options.jobs);
  std::filesystem::create_directories(out / "runs");
  KeepSettings(out, options);
  const auto db = LoadSceneDatabase(options.config_root);
  EvalRuns runs;
  const std::vector<Task> todo = ScheduleRuns(options, out, runs);
  const EvalTally tally = RunTasks(options, out, dds_config, db, todo, runs);
  WriteRunTables(out, runs);
  ReportEval(options, out, runs, tally);
  return tally.failed == 0 ? 0 : 1;
}

}  // namespace nextview::app
