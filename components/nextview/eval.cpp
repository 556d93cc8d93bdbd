#include "components/nextview/eval.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "common/component/runner.hpp"
#include "common/config/config.hpp"
#include "common/dds/participant.hpp"
#include "common/sim/rng.hpp"
#include "components/evaluator/plots.hpp"
#include "components/evaluator/statistics.hpp"
#include "components/evaluator/targets.hpp"
#include "components/nextview/episode.hpp"
#include "components/recognizer/recognizer_node.hpp"

namespace nextview::app {
namespace {

/// One true object at one step (the metrics' ObjectResult, as written to objects.csv).
struct ObjectRow {
  std::uint32_t true_instance{0};
  std::string class_name;
  bool detected{false}, class_right{false}, pose_accurate{false};
  double position_error_m{0}, angle_error_rad{0}, add_s_m{0}, diameter_m{0}, nees{0}, map_class_probability{0};
  int components{0};
};

struct StepRow {
  int step{0};
  std::uint32_t viewpoint{0};
  double movement_cost{0}, cumulative_cost{0};
  double class_detection_rate{0}, recognition_rate{0}, total_entropy{0}, mean_nees{0};
  int hypotheses{0};
  std::vector<ObjectRow> objects;  ///< empty for a run kept from before objects.csv
};

struct RunRecord {
  std::string strategy;
  int index{0};
  std::string scene;
  int objects{0};
  int steps{0};
  double movement_cost{0};
  bool terminated{false}, satisfied{false};
  double wall_s{0};
  std::string failure;
  std::vector<StepRow> rows;
};

constexpr const char* kStepHeader =
    "strategy,scene_index,scene,step,viewpoint,movement_cost,cumulative_cost,class_detection_rate,recognition_rate,"
    "total_entropy,mean_nees,hypotheses";
constexpr const char* kObjectHeader =
    "strategy,scene_index,step,true_instance,class,detected,class_right,pose_accurate,position_error_m,"
    "angle_error_rad,add_s_m,diameter_m,nees,components,map_class_probability";
constexpr const char* kRunHeader =
    "strategy,scene_index,scene,objects,steps,movement_cost,terminated,satisfied,final_class_detection_rate,"
    "final_recognition_rate,wall_s,failure";

// Numbers as the shortest text that reads back to the same double: a resumed evaluation
// computes exactly what an uninterrupted one does (rounded costs once turned a pair of equal
// paths into a tie and changed a Wilcoxon n).
std::string StepLine(const RunRecord& r, const StepRow& s) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", r.strategy, r.index, r.scene, s.step, s.viewpoint,
                     s.movement_cost, s.cumulative_cost, s.class_detection_rate, s.recognition_rate, s.total_entropy,
                     s.mean_nees, s.hypotheses);
}

std::string ObjectLine(const RunRecord& r, const StepRow& s, const ObjectRow& o) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", r.strategy, r.index, s.step, o.true_instance,
                     o.class_name, o.detected ? 1 : 0, o.class_right ? 1 : 0, o.pose_accurate ? 1 : 0,
                     o.position_error_m, o.angle_error_rad, o.add_s_m, o.diameter_m, o.nees, o.components,
                     o.map_class_probability);
}

std::string RunLine(const RunRecord& r) {
  const double cdr = r.rows.empty() ? 0.0 : r.rows.back().class_detection_rate;
  const double rr = r.rows.empty() ? 0.0 : r.rows.back().recognition_rate;
  std::string failure = r.failure;
  for (char& c : failure)
    if (c == ',' || c == '\n') c = ';';
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", r.strategy, r.index, r.scene, r.objects, r.steps,
                     r.movement_cost, r.terminated ? 1 : 0, r.satisfied ? 1 : 0, cdr, rr, r.wall_s, failure);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::filesystem::path RunFile(const std::filesystem::path& out, const std::string& strategy, int index) {
  return out / "runs" / fmt::format("{}-{:03d}.csv", strategy, index);
}

/// The run's per-object lines, beside its run file (written first: a run file that exists has
/// its objects file too, unless it was written before there were any).
std::filesystem::path ObjectsFile(const std::filesystem::path& run_file) {
  auto path = run_file;
  return path.replace_extension(".objects.csv");
}

void WriteAtomically(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream file(tmp, std::ios::trunc);
    file << text;
    if (!file.flush()) throw std::runtime_error(tmp + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

/// One file per finished run: the run line, then its step lines. Written atomically, so a
/// file that exists is complete (the evaluation resumes from these).
void SaveRun(const std::filesystem::path& path, const RunRecord& r) {
  std::string objects, run = RunLine(r) + "\n";
  for (const auto& s : r.rows) {
    run += StepLine(r, s) + "\n";
    for (const auto& o : s.objects) objects += ObjectLine(r, s, o) + "\n";
  }
  WriteAtomically(ObjectsFile(path), objects);
  WriteAtomically(path, run);
}

/// Reads the objects file into the run's steps; false when it is damaged (a missing one is a
/// run from before: no object rows).
bool LoadObjects(const std::filesystem::path& path, RunRecord& r) {
  std::ifstream file(path);
  if (!file) return true;
  std::string line;
  while (std::getline(file, line)) {
    const auto f = SplitCsv(line);
    if (f.size() < 15) return false;
    const int step = std::stoi(f[2]);
    if (step < 1 || step > static_cast<int>(r.rows.size())) return false;
    ObjectRow o;
    o.true_instance = static_cast<std::uint32_t>(std::stoul(f[3]));
    o.class_name = f[4];
    o.detected = f[5] == "1";
    o.class_right = f[6] == "1";
    o.pose_accurate = f[7] == "1";
    o.position_error_m = std::stod(f[8]);
    o.angle_error_rad = std::stod(f[9]);
    o.add_s_m = std::stod(f[10]);
    o.diameter_m = std::stod(f[11]);
    o.nees = std::stod(f[12]);
    o.components = std::stoi(f[13]);
    o.map_class_probability = std::stod(f[14]);
    r.rows[static_cast<std::size_t>(step - 1)].objects.push_back(o);
  }
  return true;
}

std::optional<RunRecord> LoadRun(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::string line;
  if (!std::getline(file, line)) return std::nullopt;
  const auto f = SplitCsv(line);
  if (f.size() < 12) return std::nullopt;
  RunRecord r;
  try {
    r.strategy = f[0];
    r.index = std::stoi(f[1]);
    r.scene = f[2];
    r.objects = std::stoi(f[3]);
    r.steps = std::stoi(f[4]);
    r.movement_cost = std::stod(f[5]);
    r.terminated = f[6] == "1";
    r.satisfied = f[7] == "1";
    r.wall_s = std::stod(f[10]);
    r.failure = f[11];
    while (std::getline(file, line)) {
      const auto s = SplitCsv(line);
      if (s.size() < 12) return std::nullopt;
      StepRow row;
      row.step = std::stoi(s[3]);
      row.viewpoint = static_cast<std::uint32_t>(std::stoul(s[4]));
      row.movement_cost = std::stod(s[5]);
      row.cumulative_cost = std::stod(s[6]);
      row.class_detection_rate = std::stod(s[7]);
      row.recognition_rate = std::stod(s[8]);
      row.total_entropy = std::stod(s[9]);
      row.mean_nees = std::stod(s[10]);
      row.hypotheses = std::stoi(s[11]);
      r.rows.push_back(row);
    }
    if (!LoadObjects(ObjectsFile(path), r)) return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;  // a damaged file: the run is done again
  }
  return r;
}

std::string Duration(double s) {
  const int total = static_cast<int>(std::lround(std::max(s, 0.0)));
  return total >= 3600 ? fmt::format("{}h{:02d}m", total / 3600, total / 60 % 60)
                       : fmt::format("{}m{:02d}s", total / 60, total % 60);
}

/// Value of a per-step series at iteration k; runs that stopped earlier keep their last value.
double AtStep(const RunRecord& r, int k, double StepRow::*field) {
  if (r.rows.empty()) return 0.0;
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(k - 1), r.rows.size() - 1);
  return r.rows[i].*field;
}

}  // namespace

std::string EvalScene(std::uint64_t seed, int index, int max_objects) {
  const std::uint64_t scene_seed = sim::Mix64(seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(index));
  const int objects =
      1 + static_cast<int>(sim::Mix64(scene_seed ^ 0x6f626aULL) % static_cast<std::uint64_t>(max_objects));
  return fmt::format("random:{}:{}", scene_seed % 1000000007ULL, objects);
}

/// The settings as sorted "key=value" lines (nested keys joined by dots; a sequence in YAML's
/// flow style): the same settings give the same lines in any order they were given.
void FlattenSettings(const YAML::Node& node, const std::string& prefix, std::vector<std::string>& lines) {
  if (node.IsMap()) {
    for (const auto& entry : node)
      FlattenSettings(entry.second,
                      prefix.empty() ? entry.first.as<std::string>() : prefix + "." + entry.first.as<std::string>(),
                      lines);
    return;
  }
  YAML::Emitter value;
  value << YAML::Flow << node;
  lines.push_back(prefix + "=" + value.c_str());
}

/// The code that makes the runs (they run in this process): FNV-1a of the running
/// executable, which links every component in. Not the shared libraries (Fast DDS, OpenCV).
std::string HashExecutable() {
  std::ifstream exe("/proc/self/exe", std::ios::binary);
  if (!exe) return "unknown";
  std::uint64_t hash = 14695981039346656037ULL;
  std::array<char, 1 << 16> chunk{};
  while (exe.read(chunk.data(), chunk.size()) || exe.gcount() > 0) {
    for (std::streamsize i = 0; i < exe.gcount(); ++i) {
      hash ^= static_cast<unsigned char>(chunk[static_cast<std::size_t>(i)]);
      hash *= 1099511628211ULL;
    }
  }
  return fmt::format("{:016x}", hash);
}

/// Read once: the settings check and the report name the same build.
const std::string& ExecutableFingerprint() {
  static const std::string fingerprint = HashExecutable();
  return fingerprint;
}

constexpr std::string_view kCodeKey = "eval.code=";

/// What decides the runs of an evaluation (not where or how fast they run: DDS, logging,
/// jobs): the code, the scenes' seed and size, the step limit, exploration, and every
/// configuration value given. Kept in <out>/settings.txt, so that a resumed evaluation never
/// mixes runs made with other settings or another build.
std::vector<std::string> EvalSettings(const EvalOptions& options) {
  std::vector<std::string> lines{
      std::string(kCodeKey) + ExecutableFingerprint(), fmt::format("eval.seed={}", options.seed),
      fmt::format("eval.max_objects={}", options.max_objects), fmt::format("eval.max_steps={}", options.max_steps),
      fmt::format("eval.explore={}", options.explore ? "true" : "false")};
  if (options.config_root.IsMap())
    for (const auto& entry : options.config_root) {
      const auto section = entry.first.as<std::string>();
      if (section != "dds" && section != "log") FlattenSettings(entry.second, section, lines);
    }
  std::sort(lines.begin(), lines.end());
  return lines;
}

/// Writes <out>/settings.txt, or checks the one there. @throws UsageError naming what differs
/// when the folder's runs were made with other settings.
void KeepSettings(const std::filesystem::path& out, const EvalOptions& options) {
  const auto path = out / "settings.txt";
  const auto now = EvalSettings(options);
  const auto write_now = [&] {
    std::string text = "# nextview eval: the settings of the runs in runs/ (a resumed evaluation must have the same)\n";
    for (const auto& line : now) text += line + "\n";
    WriteAtomically(path, text);
  };
  std::ifstream file(path);
  if (!file) {
    bool runs_before = false;
    for (const auto& entry : std::filesystem::directory_iterator(out / "runs"))
      runs_before = runs_before || entry.path().extension() == ".csv";
    if (runs_before)
      std::cerr << "nextview eval: " << (out / "runs").string()
                << " holds runs from before their settings were recorded: taken as made with these\n";
    write_now();
    return;
  }
  std::vector<std::string> before;
  for (std::string line; std::getline(file, line);)
    if (!line.empty() && line[0] != '#') before.push_back(line);
  const auto is_code = [](const std::string& line) { return line.starts_with(kCodeKey); };
  const bool code_unrecorded = std::none_of(before.begin(), before.end(), is_code);
  if (code_unrecorded) before.push_back(*std::find_if(now.begin(), now.end(), is_code));
  std::sort(before.begin(), before.end());
  if (before == now) {
    if (code_unrecorded) {
      std::cerr << "nextview eval: " << path.string()
                << " was written before the code was recorded: its runs are taken as made by this build\n";
      write_now();
    }
    return;
  }
  std::vector<std::string> differ;
  std::set_symmetric_difference(before.begin(), before.end(), now.begin(), now.end(), std::back_inserter(differ));
  std::string list;
  for (const auto& line : differ) {
    const bool was = std::binary_search(before.begin(), before.end(), line);
    list += fmt::format("\n  {} {}", was ? "was" : "now", line);
  }
  throw component::UsageError(fmt::format(
      "{}: its runs were made with other settings than these, and resuming would mix them (use another --out, or "
      "remove the folder):{}",
      path.string(), list));
}

int RunEval(const EvalOptions& options) {
  const std::filesystem::path out = options.out_dir;
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");
  if (dds_config.domain_id + options.jobs > 232) {
    throw config::ConfigError(
        "dds.domain_id",
        fmt::format("{} + {} jobs: episodes run on domains {} to {}, above DDS's 232", dds_config.domain_id,
                    options.jobs, dds_config.domain_id + 1, dds_config.domain_id + options.jobs));
  }
  std::filesystem::create_directories(out / "runs");
  KeepSettings(out, options);
  std::string database_dir;
  if (options.config_root["camera"] && options.config_root["camera"]["database_dir"])
    database_dir = options.config_root["camera"]["database_dir"].as<std::string>();
  const auto db =
      sim::BuildDatabase(sim::kDefaultDatabaseSeed,
                         database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(database_dir));

  struct Task {
    std::string strategy;
    int index;
  };
  std::vector<Task> todo;
  std::map<std::pair<std::string, int>, RunRecord> runs;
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
  const auto started = std::chrono::steady_clock::now();
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t done = 0, failed = 0;
  const bool tty = isatty(STDERR_FILENO);
  const auto progress = [&] {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(todo.size() - done) : 0.0;
    const int width = 30;
    const int filled = todo.empty() ? width : static_cast<int>(width * done / todo.size());
    std::cerr << fmt::format("{}[{}{}] {}/{} runs ({} failed), elapsed {}, ETA {}{}", tty ? "\r" : "",
                             std::string(static_cast<std::size_t>(filled), '#'),
                             std::string(static_cast<std::size_t>(width - filled), '.'), done, todo.size(), failed,
                             Duration(elapsed), Duration(eta), tty ? "" : "\n")
              << std::flush;
  };
  // Built once per machine (minutes): before the episodes, whose steps have deadlines.
  if (!todo.empty()) recognizer::RecognizerNode::PrepareCaches(options.config_root);
  progress();
  std::vector<std::thread> workers;
  for (int job = 0; job < std::max(1, options.jobs); ++job) {
    workers.emplace_back([&, job] {
      for (std::size_t t = next++; t < todo.size(); t = next++) {
        const Task task = todo[t];
        RunRecord r;
        r.strategy = task.strategy;
        r.index = task.index;
        r.scene = EvalScene(options.seed, task.index, options.max_objects);
        EpisodeOptions episode;
        {
          std::lock_guard lock(mutex);  // yaml-cpp nodes are not safe to read from two threads
          episode.config_root = YAML::Clone(options.config_root);
        }
        if (!episode.config_root.IsMap()) episode.config_root = YAML::Node(YAML::NodeType::Map);
        if (options.explore) ApplyExplorationDefaults(episode.config_root);
        episode.domain_id = dds_config.domain_id + 1 + job;
        episode.scene = r.scene;
        episode.strategy = task.strategy;
        episode.max_steps = options.max_steps;
        episode.work_dir = out / "work" / fmt::format("job{}", job);
        // Each scene its own seeds for the random policy and the camera's noise, the same
        // for every strategy (paired comparison).
        const std::string seed =
            std::to_string(sim::Mix64(options.seed ^ (0x5eedULL + static_cast<std::uint64_t>(task.index))));
        config::ApplyOverride(episode.config_root, "planner.seed=" + seed);
        config::ApplyOverride(episode.config_root, "camera.pixel_noise_seed=" + seed);
        config::ApplyOverride(episode.config_root, "camera.motion_noise_seed=" + seed);
        try {
          const EpisodeResult result = RunEpisode(episode, db);
          r.objects = static_cast<int>(result.truth.size());
          r.steps = static_cast<int>(result.steps.size());
          r.movement_cost = result.TotalMovementCost();
          r.terminated = result.terminated;
          // By the criterion, not by the step limit (steps = moves + 1 measurements).
          r.satisfied = result.satisfied && r.steps <= options.max_steps;
          r.failure = result.failure;
          r.wall_s = result.wall_s;
          double cumulative = 0.0;
          for (const auto& s : result.steps) {
            StepRow row;
            row.step = s.step;
            row.viewpoint = s.viewpoint_id;
            row.movement_cost = s.movement_cost;
            cumulative += s.movement_cost;
            row.cumulative_cost = cumulative;
            row.class_detection_rate = s.metrics.ClassDetectionRate();
            row.recognition_rate = s.metrics.RecognitionRate();
            row.total_entropy = s.scene_model.total_entropy();
            double nees = 0.0;
            int n = 0;
            for (const auto& o : s.metrics.objects) {
              if (o.detected) nees += o.nees, ++n;
            }
            row.mean_nees = n ? nees / n : 0.0;
            row.hypotheses = static_cast<int>(s.scene_model.objects().size());
            for (const auto& o : s.metrics.objects) {
              row.objects.push_back({o.true_instance_id, o.class_name, o.detected, o.class_right, o.pose_accurate,
                                     o.position_error_m, o.angle_error_rad, o.add_s_m, o.diameter_m, o.nees,
                                     o.map_class_probability, o.components});
            }
            r.rows.push_back(row);
          }
        } catch (const std::exception& e) {
          r.failure = e.what();
        }
        SaveRun(RunFile(out, r.strategy, r.index), r);
        std::lock_guard lock(mutex);
        ++done;
        failed += !r.failure.empty();
        runs[{r.strategy, r.index}] = r;
        progress();
      }
    });
  }
  for (auto& w : workers) w.join();
  if (tty) std::cerr << "\n";
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  // --- Outputs: every run and step, the summary, plots, the paired tests, the report ---
  std::ofstream runs_csv(out / "runs.csv", std::ios::trunc), steps_csv(out / "steps.csv", std::ios::trunc),
      objects_csv(out / "objects.csv", std::ios::trunc);
  runs_csv << kRunHeader << "\n";
  steps_csv << kStepHeader << "\n";
  objects_csv << kObjectHeader << "\n";
  std::map<std::string, std::vector<const RunRecord*>> by_strategy;
  for (const auto& [key, r] : runs) {
    runs_csv << RunLine(r) << "\n";
    for (const auto& s : r.rows) {
      steps_csv << StepLine(r, s) << "\n";
      for (const auto& o : s.objects) objects_csv << ObjectLine(r, s, o) << "\n";
    }
    by_strategy[r.strategy].push_back(&r);
  }
  int max_iterations = 1;
  for (const auto& [key, r] : runs) max_iterations = std::max(max_iterations, static_cast<int>(r.rows.size()));
  std::ofstream summary(out / "summary.csv", std::ios::trunc);
  summary << "strategy,runs,failed_runs,mean_steps,steps_ci95,mean_cost,cost_ci95,termination_rate";
  for (int k = 1; k <= 4; ++k) summary << fmt::format(",class_detection_rate_step{},recognition_rate_step{}", k, k);
  summary << "\n";
  evaluator::BarChart steps_chart{"Fig. 6a: steps to termination (mean, 95% interval)", "steps", {}, {}, {}};
  evaluator::BarChart cost_chart{"Fig. 6b: movement cost (mean, 95% interval)", "cost", {}, {}, {}};
  evaluator::LineChart termination{"Fig. 7a: runs terminated by iteration", "iteration", "fraction", {}, 0.0, 1.0};
  evaluator::LineChart rates{"", "iteration", "rate", {}, 0.0, 1.0};
  std::string table =
      "| strategy | runs | mean steps (95% interval) | mean movement cost | termination rate |"
      " recognition rate at steps 1 / 2 / 3 / 4 |\n|---|---|---|---|---|---|\n";
  // Per strategy, in scene order: each run's steps, cost, termination, recognition at steps 1-4.
  std::map<std::string, evaluator::StrategyRuns> runs_of;
  for (const auto& strategy : options.strategies) {
    const auto& list = by_strategy[strategy];
    auto& of = runs_of[strategy];
    int terminated = 0, failed_runs = 0;
    for (const auto* r : list) {
      if (!r->failure.empty()) ++failed_runs;
      of.steps.push_back(r->steps);
      of.movement_cost.push_back(r->movement_cost);
      of.terminated.push_back(r->terminated && r->satisfied);
      terminated += of.terminated.back();
    }
    const auto s = evaluator::Mean95(of.steps), c = evaluator::Mean95(of.movement_cost);
    const double termination_rate = list.empty() ? 0.0 : double(terminated) / list.size();
    summary << fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}", strategy, list.size(), failed_runs, s.mean,
                           s.half_width_95, c.mean, c.half_width_95, termination_rate);
    std::string recognition_at;
    for (int k = 1; k <= 4; ++k) {
      double cdr = 0.0, rr = 0.0;
      for (const auto* r : list) {
        cdr += AtStep(*r, k, &StepRow::class_detection_rate);
        of.recognition[k - 1].push_back(AtStep(*r, k, &StepRow::recognition_rate));
        rr += of.recognition[k - 1].back();
      }
      const double n = std::max<double>(1.0, static_cast<double>(list.size()));
      summary << fmt::format(",{:.4f},{:.4f}", cdr / n, rr / n);
      recognition_at += fmt::format("{}{:.3f}", k > 1 ? " / " : "", rr / n);
    }
    summary << "\n";
    table += fmt::format("| {} | {} | {:.2f} ± {:.2f} | {:.2f} ± {:.2f} | {:.1f}% | {} |\n", strategy, list.size(),
                         s.mean, s.half_width_95, c.mean, c.half_width_95, 100.0 * termination_rate, recognition_at);
    steps_chart.labels.push_back(strategy);
    steps_chart.values.push_back(s.mean);
    steps_chart.half_widths.push_back(s.half_width_95);
    cost_chart.labels.push_back(strategy);
    cost_chart.values.push_back(c.mean);
    cost_chart.half_widths.push_back(c.half_width_95);
    evaluator::LineChart::Series term{strategy, {}, {}}, det{strategy + " class", {}, {}}, rec{strategy, {}, {}};
    for (int k = 1; k <= max_iterations; ++k) {
      int by_k = 0;
      double cdr = 0.0, rr = 0.0;
      for (const auto* r : list) {
        by_k += r->terminated && r->satisfied && r->steps <= k;
        cdr += AtStep(*r, k, &StepRow::class_detection_rate);
        rr += AtStep(*r, k, &StepRow::recognition_rate);
      }
      const double n = std::max<double>(1.0, static_cast<double>(list.size()));
      term.x.push_back(k);
      term.y.push_back(by_k / n);
      det.x.push_back(k);
      det.y.push_back(cdr / n);
      rec.x.push_back(k);
      rec.y.push_back(rr / n);
    }
    termination.series.push_back(term);
    rates.series.push_back(rec);
    rates.series.push_back(det);
  }
  evaluator::WriteBarChart(out / "fig6a_steps.png", steps_chart);
  evaluator::WriteBarChart(out / "fig6b_cost.png", cost_chart);
  evaluator::WriteLineChart(out / "fig7a_termination.png", termination);
  rates.title = "Fig. 7b: recognition rate; 'class': class detection rate";
  evaluator::WriteLineChart(out / "fig7b_rates.png", rates);

  std::string tests;
  // Greedy against each baseline, and the baselines against each other (the paper's
  // ordering: greedy, incremental, random). W+ sums the ranks where the first has more.
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& strategy : options.strategies)
    if (strategy != "greedy") pairs.emplace_back("greedy", strategy);
  pairs.emplace_back("incremental", "random");
  for (const auto& [a, b] : pairs) {
    if (!runs_of.count(a) || !runs_of.count(b) || runs_of[a].steps.size() != runs_of[b].steps.size()) continue;
    if (tests.empty()) tests = "| pair | steps: W+, n, p (two-sided) | movement cost: W+, n, p |\n|---|---|---|\n";
    const auto ws = evaluator::WilcoxonSignedRank(runs_of[a].steps, runs_of[b].steps);
    const auto wc = evaluator::WilcoxonSignedRank(runs_of[a].movement_cost, runs_of[b].movement_cost);
    tests += fmt::format("| {} vs {} | {:.1f}, {}, {:.3g}{} | {:.1f}, {}, {:.3g}{} |\n", a, b, ws.w_plus, ws.n,
                         ws.p_two_sided, ws.exact ? " (exact)" : "", wc.w_plus, wc.n, wc.p_two_sided,
                         wc.exact ? " (exact)" : "");
  }
  // Runs kept from an earlier invocation are not timed again: their episodes' own times say
  // what the whole evaluation cost.
  double episodes_s = 0.0;
  for (const auto& [key, r] : runs) episodes_s += r.wall_s;
  // The time target is judged only on an evaluation done in one invocation.
  const bool all_now = todo.size() == runs.size();
  std::string targets;
  int missed = 0;
  if (failed > 0) {
    // A failed run's partial steps and cost would pair as if it were a run.
    targets =
        fmt::format("Targets not judged: {} run{} failed (rerun to resume them).\n", failed, failed == 1 ? "" : "s");
  } else {
    const auto checks = evaluator::JudgeTargets(runs_of, all_now ? std::optional(wall_s) : std::nullopt);
    targets = fmt::format(
        "Targets judged on these runs{}{}. Differences are paired (the first named minus the other, same "
        "scenes) with a 95% interval of their mean; p is the two-sided Wilcoxon signed-rank test's.\n\n",
        options.scenes == 80 ? "" : fmt::format(" ({} scenes; the targets are set for the default 80)", options.scenes),
        all_now ? ""
                : fmt::format(" (the time is not judged: {} runs were kept from before)", runs.size() - todo.size()));
    targets += checks.empty() ? "No target applies to these strategies.\n" : "| target | measured | |\n|---|---|---|\n";
    for (const auto& check : checks) {
      targets += fmt::format("| {} | {} | {} |\n", check.target, check.measured, check.met ? "met" : "**missed**");
      missed += !check.met;
    }
  }
  std::ofstream report(out / "report.md", std::ios::trunc);
  report << "# nextview evaluation: strategies compared (paper VI.B, Figs. 6 and 7)\n\n"
         << fmt::format(
                "{} random scenes (seed {}, 1 to {} objects from the 100-class database), strategies {}, start "
                "viewpoint {}, step limit {}; {} episodes at once; this invocation took {} ({} runs done in "
                "it); the {} episodes took {} together. Build {} (every setting in settings.txt).\n\n",
                options.scenes, options.seed, options.max_objects, fmt::join(options.strategies, ", "),
                StartViewpoint(options.config_root), options.max_steps, options.jobs, Duration(wall_s), todo.size(),
                runs.size(), Duration(episodes_s), ExecutableFingerprint())
         << "## Summary\n\n"
         << table
         << (options.explore
                 ? "\nTermination: every object's Eq. 13 bound under the threshold and no viewpoint left that would "
                   "reveal more than planner.explore_until_m3 of unknown workspace (beyond the paper: exploration; "
                   "unknown space a view taken saw through and left unknown counts nothing for that view again "
                   "and half for another, space it had behind occupied cells nothing for it again), within the step "
                   "limit."
                 : "\nTermination: every object's Eq. 13 bound under the threshold within the step limit (the paper's "
                   "planner, no exploration).")
         << " Recognition: class right and ADD-S under 10% of the object's diameter.\n\n"
         << "## Targets\n\n"
         << targets << "\n"
         << "## Paired tests (Wilcoxon signed-rank, same scenes)\n\n"
         << tests
         << "\n## Beside the paper\n\nThe paper (Eidenberger & Scharinger 2010, Fig. 6) reports 1.68 average steps for "
            "its planner over 80 runs, fewer steps and lower movement cost than the random and incremental "
            "strategies."
         << (options.explore
                 ? " Its runs end when the objects found are known well enough; these also explore the occluded "
                   "space (the paper's future work), which takes more views: the step counts compare strategies "
                   "here, not this system with the paper's. Without exploration (`--no-explore`) every strategy "
                   "stops after the first view, whose detections (millimetres, a degree) already meet the entropy "
                   "threshold.\n\n"
                 : "\n\n")
         << "![steps](fig6a_steps.png) ![cost](fig6b_cost.png)\n\n![termination](fig7a_termination.png) "
            "![rates](fig7b_rates.png)\n";
  std::cerr << fmt::format("nextview eval: {} runs ({} failed) in {}; report {}\n", runs.size(), failed,
                           Duration(wall_s), (out / "report.md").string());
  std::cout << table << "\n" << tests << "\n" << targets;
  if (missed) std::cerr << fmt::format("nextview eval: {} target(s) missed (report.md, Targets)\n", missed);
  return failed == 0 ? 0 : 1;
}

}  // namespace nextview::app
