#include "components/nextview/eval_records.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace nextview::app {
namespace {

constexpr const char* kStepHeader =
    "strategy,scene_index,scene,step,viewpoint,movement_cost,cumulative_cost,class_detection_rate,recognition_rate,"
    "total_entropy,mean_nees,hypotheses";
constexpr const char* kObjectHeader =
    "strategy,scene_index,step,true_instance,class,detected,class_right,pose_accurate,position_error_m,"
    "angle_error_rad,add_s_m,diameter_m,nees,components,map_class_probability";
constexpr const char* kRunHeader =
    "strategy,scene_index,scene,objects,steps,movement_cost,terminated,satisfied,final_class_detection_rate,"
    "final_recognition_rate,wall_s,failure";
// Fields of each line (a line with fewer is damaged).
constexpr std::size_t kRunFields = 12, kStepFields = 12, kObjectFields = 15;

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

/// The run's per-object lines, beside its run file (written first: a run file that exists has
/// its objects file too, unless it was written before there were any).
std::filesystem::path ObjectsFile(const std::filesystem::path& run_file) {
  auto path = run_file;
  return path.replace_extension(".objects.csv");
}

StepRow RowOfStep(const StepRecord& s, double cumulative_cost) {
  StepRow row;
  row.step = s.step;
  row.viewpoint = s.viewpoint_id;
  row.movement_cost = s.movement_cost;
  row.cumulative_cost = cumulative_cost;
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
  return row;
}

ObjectRow ParseObjectRow(const std::vector<std::string>& f) {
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
  return o;
}

StepRow ParseStepRow(const std::vector<std::string>& s) {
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
  return row;
}

/// The run line's fields (final rates are the last step's, read back from the steps).
RunRecord ParseRunLine(const std::vector<std::string>& f) {
  RunRecord r;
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
  return r;
}

/// Reads the objects file into the run's steps; false when it is damaged (a missing one is a
/// run from before: no object rows).
bool LoadObjects(const std::filesystem::path& path, RunRecord& r) {
  std::ifstream file(path);
  if (!file) return true;
  std::string line;
  while (std::getline(file, line)) {
    const auto f = SplitCsv(line);
    if (f.size() < kObjectFields) return false;
    const int step = std::stoi(f[2]);
    if (step < 1 || step > static_cast<int>(r.rows.size())) return false;
    r.rows[static_cast<std::size_t>(step - 1)].objects.push_back(ParseObjectRow(f));
  }
  return true;
}

}  // namespace

void RecordEpisode(const EpisodeResult& result, int max_steps, RunRecord& r) {
  r.objects = static_cast<int>(result.truth.size());
  r.steps = static_cast<int>(result.steps.size());
  r.movement_cost = result.TotalMovementCost();
  r.terminated = result.terminated;
  // By the criterion, not by the step limit (steps = moves + 1 measurements).
  r.satisfied = result.satisfied && r.steps <= max_steps;
  r.failure = result.failure;
  r.wall_s = result.wall_s;
  double cumulative = 0.0;
  for (const auto& s : result.steps) {
    cumulative += s.movement_cost;
    r.rows.push_back(RowOfStep(s, cumulative));
  }
}

std::filesystem::path RunFile(const std::filesystem::path& out, const std::string& strategy, int index) {
  return out / "runs" / fmt::format("{}-{:03d}.csv", strategy, index);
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

void SaveRun(const std::filesystem::path& path, const RunRecord& r) {
  std::string objects, run = RunLine(r) + "\n";
  for (const auto& s : r.rows) {
    run += StepLine(r, s) + "\n";
    for (const auto& o : s.objects) objects += ObjectLine(r, s, o) + "\n";
  }
  WriteAtomically(ObjectsFile(path), objects);
  WriteAtomically(path, run);
}

std::optional<RunRecord> LoadRun(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::string line;
  if (!std::getline(file, line)) return std::nullopt;
  const auto f = SplitCsv(line);
  if (f.size() < kRunFields) return std::nullopt;
  try {
    RunRecord r = ParseRunLine(f);
    while (std::getline(file, line)) {
      const auto s = SplitCsv(line);
      if (s.size() < kStepFields) return std::nullopt;
      r.rows.push_back(ParseStepRow(s));
    }
    if (!LoadObjects(ObjectsFile(path), r)) return std::nullopt;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // a damaged file: the run is done again
  }
}

void WriteRunTables(const std::filesystem::path& out, const EvalRuns& runs) {
  std::ofstream runs_csv(out / "runs.csv", std::ios::trunc), steps_csv(out / "steps.csv", std::ios::trunc),
      objects_csv(out / "objects.csv", std::ios::trunc);
  runs_csv << kRunHeader << "\n";
  steps_csv << kStepHeader << "\n";
  objects_csv << kObjectHeader << "\n";
  for (const auto& [key, r] : runs) {
    runs_csv << RunLine(r) << "\n";
    for (const auto& s : r.rows) {
      steps_csv << StepLine(r, s) << "\n";
      for (const auto& o : s.objects) objects_csv << ObjectLine(r, s, o) << "\n";
    }
  }
}

}  // namespace nextview::app
