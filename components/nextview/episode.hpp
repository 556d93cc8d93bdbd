#pragma once
/// @file
/// One episode of the perception loop (paper VI.A): camera (sim), recognizer, scene model and
/// planner on one DDS domain, in this process (one thread each, as `nextview run a b c d`) or
/// each in a process of its own, observed from outside over DDS: the observer sends the first
/// viewpoint command, then the planner drives the camera until it says terminate. Each step
/// (one measurement, its scene model and the plan made from it) is scored against the
/// simulated ground truth. `nextview demo` and `nextview eval` run episodes.

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/sim/database.hpp"
#include "components/evaluator/metrics.hpp"
#include "nextview_msgs/msg/GroundTruthObject.h"
#include "nextview_msgs/msg/Measurement.h"
#include "nextview_msgs/msg/PlanResult.h"
#include "nextview_msgs/msg/SceneModel.h"

namespace nextview::app {

struct EpisodeOptions {
  /// The whole config tree; the episode sets dds.domain_id, camera.scene, planner.strategy,
  /// planner.max_steps and the scene model's snapshot file on a copy.
  YAML::Node config_root;
  int domain_id{0};
  std::string scene{"kitchen-fig4"};
  std::string strategy{"greedy"};
  int max_steps{10};
  /// Where the components come from: threads of this process, a `nextview run <name>` child
  /// process each, or none (attach: they run elsewhere, e.g. started by `nextview launch`
  /// on other hosts, and the config only sets this observer's DDS options).
  enum class Start { kThreads, kProcesses, kAttach };
  Start start{Start::kThreads};
  /// Longest wait for every link of the loop to be discovered.
  std::chrono::seconds discovery_timeout{120};
  /// Where the scene model keeps its snapshot (a fresh file per episode).
  std::filesystem::path work_dir;
  /// Longest wait for one step (measurement -> scene model -> plan).
  std::chrono::milliseconds step_timeout{std::chrono::seconds(90)};
  /// The first view is commanded again after this long without a plan.
  std::chrono::milliseconds first_view_repeat{std::chrono::seconds(10)};
  /// How long the first view waits for the camera's latched ground truth; without it by then
  /// the first capture's is taken (EpisodeResult::ground_truth_late).
  std::chrono::seconds latched_truth_wait{20};
  /// Longest wait for the ground truth in all, latched or with a capture (rarely, about 1
  /// episode in 500, the latched sample never arrives).
  std::chrono::seconds truth_timeout{120};
  /// The camera rides on the simulated robot (robot_sim): moves take time, poses are measured.
  bool robot{false};
  /// The Foxglove bridge runs beside the loop (foxglove_bridge), for watching it live.
  bool live_view{false};
  /// Keep the stereo images of each step (for the report).
  bool keep_images{false};
  /// Called once every component is up and matched, before the first command (a recorder
  /// can wait here until it has subscribed to everything).
  std::function<void()> before_first_view;
};

struct StepRecord {
  int step{0};  ///< 1-based: the n-th measurement
  std::uint32_t viewpoint_id{0};
  /// Movement cost of the move that led here (0 for the start viewpoint).
  double movement_cost{0.0};
  nextview_msgs::msg::Measurement measurement;
  nextview_msgs::msg::SceneModel scene_model;
  nextview_msgs::msg::PlanResult plan;
  evaluator::SceneResult metrics;
  /// RGB left/right images of this step when keep_images (width x height x 3).
  std::vector<std::uint8_t> left_rgb, right_rgb;
  int image_width{0}, image_height{0};
};

struct EpisodeResult {
  std::vector<evaluator::TrueObject> truth;
  std::vector<StepRecord> steps;
  /// The planner said terminate (every object satisfied or its step limit).
  bool terminated{false};
  /// All objects satisfied at the end (the planner's reason to stop, not the step limit).
  bool satisfied{false};
  /// Why the episode ended early (timeout, a component failed); empty when it ran through.
  std::string failure;
  double wall_s{0.0};
  /// How often the first view had to be commanded again (its images were lost).
  int first_view_repeats{0};
  /// Plans made again from the same scene model: the move chosen before failed.
  int replans{0};
  /// The camera's latched ground truth did not come before the first view: it was taken from
  /// the first capture's (see RunEpisode).
  bool ground_truth_late{false};
  [[nodiscard]] double TotalMovementCost() const;
};

/// Called as each step completes, with the episode so far (printing, reports).
using OnStep = std::function<void(const StepRecord&, const EpisodeResult&)>;

/// Runs one episode. `on_step` is called as each step completes.
/// @throws std::runtime_error when the components cannot start.
EpisodeResult RunEpisode(const EpisodeOptions& options, const sim::ObjectDatabase& db, const OnStep& on_step = {});

/// The object database the camera renders from (`camera.database_dir`, else the default
/// cache; built once, then read from there): for scoring and plots.
sim::ObjectDatabase LoadSceneDatabase(const YAML::Node& config_root);

/// Whether the configured planner explores occluded space: it does not terminate while a view
/// would still reveal more than `planner.explore_until_m3` of it (> 0; the explore profile).
/// False for a planner configuration the planner would refuse (its episodes fail).
bool PlannerExplores(const YAML::Node& config_root);

/// The viewpoint an episode starts at: `world.start_viewpoint` of the configuration.
/// @throws config::ConfigError for a bad world section.
std::uint32_t StartViewpoint(const YAML::Node& config_root);

/// Ground truth of the scene as the evaluator reads it.
std::vector<evaluator::TrueObject> TrueObjectsFromMsg(
    const std::vector<nextview_msgs::msg::GroundTruthObject>& objects);

}  // namespace nextview::app
