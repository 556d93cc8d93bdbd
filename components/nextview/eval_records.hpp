#pragma once
// The records of `nextview eval`: one run (a strategy on a scene) with its steps and their
// objects, as the evaluation keeps them in <out>/runs/ (one file per finished run, so that it
// resumes) and writes them to runs.csv, steps.csv and objects.csv.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "components/nextview/episode.hpp"

namespace nextview::app {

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

/// Every run of an evaluation by (strategy, scene index): the order of the CSV files.
using EvalRuns = std::map<std::pair<std::string, int>, RunRecord>;

/// Fills `run` (its strategy, index and scene already set) from its episode; `max_steps` is
/// the step limit (satisfied counts only within it).
void RecordEpisode(const EpisodeResult& result, int max_steps, RunRecord& run);

/// <out>/runs/<strategy>-<index>.csv.
std::filesystem::path RunFile(const std::filesystem::path& out, const std::string& strategy, int index);

/// Writes the run's file (and its objects file beside it), each atomically: a run file that
/// exists is complete.
void SaveRun(const std::filesystem::path& path, const RunRecord& run);

/// The run kept in `path`; nothing when it is missing or damaged (the run is done again).
std::optional<RunRecord> LoadRun(const std::filesystem::path& path);

/// runs.csv, steps.csv and objects.csv in `out`: every run, step and object, with headers.
void WriteRunTables(const std::filesystem::path& out, const EvalRuns& runs);

/// Writes `text` to `path` through a temporary file and a rename. @throws std::runtime_error.
void WriteAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace nextview::app
