#include "components/nextview/episode.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "common/component/status.hpp"
#include "common/config/config.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/dds/discovery.hpp"
#include "common/dds/endpoint.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/log/log.hpp"
#include "common/sim/camera.hpp"
#include "common/world/world.hpp"
#include "components/nextview/children.hpp"
#include "components/nextview/registry.hpp"
#include "components/planner/planner_node.hpp"
#include "nextview_msgs/msg/GroundTruth.h"
#include "nextview_msgs/msg/ViewpointCommand.h"
#include "sensor_msgs/msg/Image.h"

namespace nextview::app {
namespace {

using Clock = std::chrono::steady_clock;
using sensor_msgs::msg::Image;

const std::vector<std::string> kLoopComponents = {"camera", "recognizer", "scene_model", "planner"};

/// The loop's components, the simulated robot when it carries the camera (with camera motion
/// external and no robot_sim, a robot elsewhere does), and the live view when asked for.
std::vector<std::string> LoopComponentNames(const EpisodeOptions& options) {
  std::vector<std::string> names = kLoopComponents;
  if (options.robot) names.push_back("robot_sim");
  if (options.live_view) names.push_back("foxglove_bridge");
  return names;
}

// How often the observer looks again while it waits: for the loop's links to be discovered,
// and for a plan.
constexpr std::chrono::milliseconds kDiscoveryPoll{50};
constexpr std::chrono::milliseconds kPlanPoll{100};
// Seen with Fast DDS 2.9's discovery server when the server and its clients start at the
// same moment: an early super client never hears of some endpoints, while one that joins
// later hears of all. Join again this often until the loop is complete.
constexpr std::chrono::seconds kDiscoveryRejoin{10};
// A plan's scene model and measurement may still be in flight to the observer: looked for
// this many times, this far apart (1 s), and the step's stereo pair 2 s.
constexpr int kInFlightPolls = 50;
constexpr int kImagePairPolls = 100;
constexpr std::chrono::milliseconds kInFlightPoll{20};
// Samples the observer's readers keep: every step's measurement, scene model and plan of an
// episode; the newest few images (the next step's pair is newer).
constexpr std::int32_t kObservedDepth = 50;
constexpr std::int32_t kImagesKept = 4;

/// The loop's components as threads of this process, sharing one participant.
class InProcessComponents {
 public:
  InProcessComponents(const YAML::Node& root, const dds::DdsConfig& dds_config, const std::vector<std::string>& names)
      : participant_(dds_config, "nextview_loop"), context_{participant_, root} {
    for (const auto& name : names) {
      const auto* info = AllComponents().Find(name);
      if (!info) throw std::runtime_error("component '" + name + "' is not built into this nextview");
      components_.push_back(info->create(context_));
    }
    for (auto& c : components_) {
      threads_.emplace_back([this, component = c.get()] {
        try {
          component->Run();
        } catch (const std::exception& e) {
          std::lock_guard lock(mutex_);
          failure_ = component->name() + " failed: " + e.what();
        }
      });
    }
  }
  ~InProcessComponents() {
    for (auto& c : components_) c->Stop();
    for (auto& t : threads_) t.join();
  }
  std::string failure() const {
    std::lock_guard lock(mutex_);
    return failure_;
  }

 private:
  dds::Participant participant_;
  component::Context context_;
  std::vector<std::unique_ptr<component::Component>> components_;
  std::vector<std::thread> threads_;
  mutable std::mutex mutex_;
  std::string failure_;
};

/// The loop's components as `nextview run <name>` children, configured by one YAML file.
class ChildProcesses {
 public:
  ChildProcesses(const YAML::Node& root, const std::filesystem::path& work_dir, const std::vector<std::string>& names) {
    const std::string config_path = (work_dir / "loop-config.yaml").string();
    {
      std::ofstream file(config_path);
      file << YAML::Dump(root) << "\n";
    }
    for (const auto& name : names) {
      children_.push_back(std::make_unique<ChildProcess>(
          name, std::vector<std::string>{SelfExecutable().string(), "run", name, "--config", config_path}));
    }
  }
  ~ChildProcesses() { StopAll(children_); }
  /// A child that has exited names itself here.
  std::string failure() {
    for (auto& c : children_) {
      if (c->Exited()) return c->name() + " " + c->exit_text();
    }
    return {};
  }

 private:
  std::vector<std::unique_ptr<ChildProcess>> children_;
};

/// The loop's components wherever EpisodeOptions::start puts them (none when attached).
class LoopComponents {
 public:
  LoopComponents(EpisodeOptions::Start start, const YAML::Node& root, const dds::DdsConfig& dds_config,
                 const std::filesystem::path& work_dir, const std::vector<std::string>& names) {
    if (start == EpisodeOptions::Start::kProcesses) {
      children_ = std::make_unique<ChildProcesses>(root, work_dir, names);
    } else if (start == EpisodeOptions::Start::kThreads) {
      threads_ = std::make_unique<InProcessComponents>(root, dds_config, names);
    }
  }
  /// Why a component stopped; empty while every one runs.
  std::string failure() {
    if (children_) return children_->failure();
    return threads_ ? threads_->failure() : std::string();
  }

 private:
  std::unique_ptr<InProcessComponents> threads_;
  std::unique_ptr<ChildProcesses> children_;
};

std::unique_ptr<dds::Reader<Image>> ImageReader(dds::Participant& participant, const std::string& topic, bool wanted) {
  if (!wanted) return nullptr;
  return std::make_unique<dds::Reader<Image>>(participant, topic, dds::Qos::Default().KeepLast(kImagesKept));
}

/// What the episode watches the loop through: every topic it scores, and the camera's command.
struct Observer {
  Observer(const dds::DdsConfig& dds_config, bool keep_images)
      : participant(dds_config, "nextview_observer"),
        ground_truth(participant, "sim/ground_truth", dds::Qos::Latched()),
        measurements(participant, "recognizer/measurement", dds::Qos::Default().KeepLast(kObservedDepth)),
        scene_models(participant, "scene_model/objects", dds::Qos::Latched().KeepLast(kObservedDepth)),
        plans(participant, "planner/plan", dds::Qos::Default().KeepLast(kObservedDepth)),
        left(ImageReader(participant, "camera/left/image_raw", keep_images)),
        right(ImageReader(participant, "camera/right/image_raw", keep_images)),
        go_to(participant, "camera/goto") {}
  dds::Participant participant;
  dds::Reader<nextview_msgs::msg::GroundTruth> ground_truth;
  dds::Reader<nextview_msgs::msg::Measurement> measurements;
  dds::Reader<nextview_msgs::msg::SceneModel> scene_models;
  dds::Reader<nextview_msgs::msg::PlanResult> plans;
  std::unique_ptr<dds::Reader<Image>> left, right;  ///< only with EpisodeOptions::keep_images
  dds::Writer<nextview_msgs::msg::ViewpointCommand> go_to;
};

int Count(const std::vector<dds::DiscoveredTopic>& topics, const std::string& ros_topic, bool writers) {
  int n = 0;
  for (const auto& t : topics) {
    if (dds::ToRosTopicName(t.dds_name) == "/" + ros_topic) n += writers ? t.writers : t.readers;
  }
  return n;
}

/// Every link of the loop is matched: images reach the recognizer, measurements the scene
/// model, scene models the planner, and the planner and the observer can command the camera
/// (the observer's own readers counted out).
bool LoopLinked(const std::vector<dds::DiscoveredTopic>& topics, bool keep_images) {
  const int image_readers = Count(topics, "camera/left/image_raw", false) - (keep_images ? 1 : 0);
  return image_readers >= 1 && Count(topics, "camera/right/image_raw", false) >= 1 &&
         Count(topics, "recognizer/measurement", false) >= 2 && Count(topics, "scene_model/objects", false) >= 2 &&
         Count(topics, "camera/goto", true) >= 2 && Count(topics, "camera/goto", false) >= 1 &&
         Count(topics, "planner/plan", true) >= 1;
}

/// Waits until the loop is linked; returns why it is not (a component failed, the timeout),
/// empty when it is.
std::string WaitForLoop(const dds::DdsConfig& dds_config, std::unique_ptr<dds::TopicDiscovery>& discovery,
                        LoopComponents& loop, const EpisodeOptions& options) {
  const auto ready_by = Clock::now() + options.discovery_timeout;
  auto rejoin_at = Clock::now() + kDiscoveryRejoin;
  while (true) {
    if (Clock::now() > rejoin_at) {
      discovery = std::make_unique<dds::TopicDiscovery>(dds_config);
      rejoin_at = Clock::now() + kDiscoveryRejoin;
    }
    if (LoopLinked(discovery->Topics(), options.keep_images)) return {};
    if (auto f = loop.failure(); !f.empty()) return f;
    if (Clock::now() > ready_by)
      return "the loop's components did not discover each other within " +
             std::to_string(options.discovery_timeout.count()) + " s";
    std::this_thread::sleep_for(kDiscoveryPoll);
  }
}

/// The scene's ground truth, taken once. The camera latches it at its start and writes it
/// again with every capture: when the latched sample never arrives, a capture's brings it.
class GroundTruthTaker {
 public:
  explicit GroundTruthTaker(dds::Reader<nextview_msgs::msg::GroundTruth>& reader) : reader_(reader) {}
  /// Waits until `until` unless it is taken already; true once it is (then in `truth`).
  bool Take(Clock::time_point until, std::vector<evaluator::TrueObject>& truth) {
    if (!taken_) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      taken_ = reader_.WaitTakeOne(std::max(wait, std::chrono::milliseconds(0)));
      if (taken_) truth = TrueObjectsFromMsg(taken_->objects());
    }
    return taken_.has_value();
  }

 private:
  dds::Reader<nextview_msgs::msg::GroundTruth>& reader_;
  std::optional<nextview_msgs::msg::GroundTruth> taken_;
};

/// The first view: the start viewpoint (the camera is already there; this takes the picture).
/// Its images can be lost (a reader matched a moment after the capture): it is asked again
/// while no step has come. Later views are the planner's to repeat (command_repeat_s).
class FirstView {
 public:
  FirstView(dds::Writer<nextview_msgs::msg::ViewpointCommand>& go_to, const world::WorldConfig& world,
            std::chrono::milliseconds repeat_after)
      : go_to_(go_to), repeat_after_(repeat_after) {
    component::StampNow(command_.header().stamp());
    command_.header().frame_id(world.frame);
    command_.sequence_number(1);
    command_.viewpoint_id(world.start_viewpoint);
    go_to_.Write(command_);
    ask_again_at_ = Clock::now() + repeat_after_;
  }
  /// Commands it again (the same command, sequence 1) when it is due; true when it did.
  bool RepeatIfDue() {
    if (Clock::now() <= ask_again_at_) return false;
    component::StampNow(command_.header().stamp());
    go_to_.Write(command_);
    ask_again_at_ = Clock::now() + repeat_after_;
    return true;
  }

 private:
  dds::Writer<nextview_msgs::msg::ViewpointCommand>& go_to_;
  std::chrono::milliseconds repeat_after_;
  nextview_msgs::msg::ViewpointCommand command_;
  Clock::time_point ask_again_at_;
};

/// What the observer has received, by sequence number, and the step a plan completes.
class StepCollector {
 public:
  explicit StepCollector(Observer& observer) : o_(observer) {}

  void TakeAvailable() {
    TakeMeasurements();
    TakeSceneModels();
    TakeImages();
  }

  /// The step `plan` completes, numbered `number`: the scene model it was made from, the
  /// measurement behind that and, with `keep_images`, the measurement's stereo pair. Nothing
  /// for a plan from before the first view.
  std::optional<StepRecord> Collect(const nextview_msgs::msg::PlanResult& plan, int number, bool keep_images) {
    for (int i = 0; i < kInFlightPolls && !models_.count(plan.scene_sequence()); ++i) {
      std::this_thread::sleep_for(kInFlightPoll);
      TakeSceneModels();
    }
    const auto model_it = models_.find(plan.scene_sequence());
    if (model_it == models_.end()) return std::nullopt;
    const auto& model = model_it->second;
    if (model.measurement_sequence() == 0) return std::nullopt;
    for (int i = 0; i < kInFlightPolls && !measurements_.count(model.measurement_sequence()); ++i) {
      std::this_thread::sleep_for(kInFlightPoll);
      TakeMeasurements();
    }
    StepRecord step;
    step.step = number;
    step.scene_model = model;
    step.plan = plan;
    if (auto it = measurements_.find(model.measurement_sequence()); it != measurements_.end()) {
      step.measurement = it->second;
      step.viewpoint_id = it->second.viewpoint_id();
    }
    if (keep_images) PairImages(step);
    return step;
  }

 private:
  void TakeMeasurements() {
    o_.measurements.TakeAll([&](const auto& m, const auto&) { measurements_[m.sequence_number()] = m; });
  }
  void TakeSceneModels() {
    o_.scene_models.TakeAll([&](const auto& m, const auto&) { models_[m.sequence_number()] = m; });
  }
  void TakeImages() {
    if (o_.left) o_.left->TakeAll([&](const auto& m, const auto&) { left_images_.push_back(m); });
    if (o_.right) o_.right->TakeAll([&](const auto& m, const auto&) { right_images_.push_back(m); });
  }

  /// The pair the measurement came from (same stamp); it may still be on its way.
  void PairImages(StepRecord& step) {
    const auto& stamp = step.measurement.header().stamp();
    const auto same_stamp = [&](const Image& image) {
      return image.header().stamp().sec() == stamp.sec() && image.header().stamp().nanosec() == stamp.nanosec();
    };
    const Image* l = nullptr;
    const Image* r = nullptr;
    for (int i = 0; i < kImagePairPolls; ++i) {
      TakeImages();
      const auto lit = std::find_if(left_images_.rbegin(), left_images_.rend(), same_stamp);
      const auto rit = std::find_if(right_images_.rbegin(), right_images_.rend(), same_stamp);
      l = lit == left_images_.rend() ? nullptr : &*lit;
      r = rit == right_images_.rend() ? nullptr : &*rit;
      if (l && r) break;
      std::this_thread::sleep_for(kInFlightPoll);
    }
    if (l && r) {
      step.image_width = static_cast<int>(l->width());
      step.image_height = static_cast<int>(l->height());
      step.left_rgb = l->data();
      step.right_rgb = r->data();
    }
    while (left_images_.size() > static_cast<std::size_t>(kImagesKept)) left_images_.erase(left_images_.begin());
    while (right_images_.size() > static_cast<std::size_t>(kImagesKept)) right_images_.erase(right_images_.begin());
  }

  Observer& o_;
  std::map<std::uint64_t, nextview_msgs::msg::Measurement> measurements_;
  std::map<std::uint64_t, nextview_msgs::msg::SceneModel> models_;
  std::vector<Image> left_images_, right_images_;
};

/// The episode's configuration: the given one with this episode's domain, scene, strategy,
/// step limit and a fresh snapshot file in work_dir.
YAML::Node EpisodeConfig(const EpisodeOptions& options) {
  YAML::Node root = YAML::Clone(options.config_root);
  if (!root || !root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  std::filesystem::create_directories(options.work_dir);
  config::ApplyOverride(root, "dds.domain_id=" + std::to_string(options.domain_id));
  config::ApplyOverride(root, "camera.scene=" + options.scene);
  // The first view is the observer's command, so that no image goes out before every
  // component listens.
  config::ApplyOverride(root, "camera.capture_at_start=false");
  config::ApplyOverride(root, "camera.rate_hz=0");  // one capture per command: a step per view
  if (options.robot) {
    config::ApplyOverride(root, "camera.motion=external");
    config::ApplyOverride(root, "planner.pose_source=tf");  // a plan after a failed move starts where it stopped
  }
  // A port in use (another demo's live view) must not end the episode.
  if (options.live_view) config::ApplyOverride(root, "foxglove_bridge.required=false");
  config::ApplyOverride(root, "planner.strategy=" + options.strategy);
  config::ApplyOverride(root, "planner.max_steps=" + std::to_string(options.max_steps));
  config::ApplyOverride(root, "scene_model.snapshot_file=" + (options.work_dir / "scene_model.snapshot").string());
  std::filesystem::remove(options.work_dir / "scene_model.snapshot");
  return root;
}

/// Why no plan came this time is the episode's end: a component failed, or the step's time
/// is up. Empty: wait on.
std::string WhyNoPlan(LoopComponents& loop, Clock::time_point deadline, const EpisodeOptions& options,
                      std::size_t steps) {
  if (auto f = loop.failure(); !f.empty()) return f;
  if (Clock::now() > deadline)
    return "no plan within " + std::to_string(options.step_timeout.count() / 1000) + " s of step " +
           std::to_string(steps + 1);
  return {};
}

/// The movement cost of the move the plan chose (0 when it chose none).
double ChosenCost(const nextview_msgs::msg::PlanResult& plan) {
  double cost = 0.0;
  for (const auto& c : plan.candidates()) {
    if (c.viewpoint_id() == plan.chosen_viewpoint()) cost = c.cost();
  }
  return cost;
}

/// Scores the step against the ground truth; returns why it cannot be (no ground truth, an
/// invalid scene model), empty when it is.
std::string ScoreStep(StepRecord& step, GroundTruthTaker& truth, Clock::time_point truth_by,
                      const EpisodeOptions& options, const sim::ObjectDatabase& db, EpisodeResult& result) {
  if (!truth.Take(truth_by, result.truth))
    return "no ground truth from the camera within " + std::to_string(options.truth_timeout.count()) +
           " s (neither latched at its start nor with a capture)";
  try {
    step.metrics = evaluator::Evaluate(convert::FromSceneModelMsg(step.scene_model), result.truth, db);
  } catch (const std::exception& e) {
    return std::string("the scene model of step ") + std::to_string(step.step) + " is invalid: " + e.what();
  }
  return {};
}

}  // namespace

double EpisodeResult::TotalMovementCost() const {
  double total = 0.0;
  for (const auto& s : steps) total += s.movement_cost;
  return total;
}

std::uint32_t StartViewpoint(const YAML::Node& config_root) { return world::LoadWorld(config_root).start_viewpoint; }

sim::ObjectDatabase LoadSceneDatabase(const YAML::Node& config_root) {
  std::string database_dir;
  if (config_root["camera"] && config_root["camera"]["database_dir"])
    database_dir = config_root["camera"]["database_dir"].as<std::string>();
  return sim::BuildDatabase(sim::kDefaultDatabaseSeed,
                            database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(database_dir));
}

bool PlannerExplores(const YAML::Node& config_root) {
  try {
    return config::Load<planner::PlannerNode::Config>(config_root, "planner").planner.explore_until_m3 > 0.0;
  } catch (const config::ConfigError&) {
    return false;
  }
}

std::vector<evaluator::TrueObject> TrueObjectsFromMsg(
    const std::vector<nextview_msgs::msg::GroundTruthObject>& objects) {
  std::vector<evaluator::TrueObject> truth;
  for (const auto& o : objects) {
    evaluator::TrueObject t;
    t.instance_id = o.instance_id();
    t.class_id = o.class_id();
    t.class_name = o.class_name();
    t.X_world_object = convert::FromPoseMsg(o.pose(), "ground_truth.pose");
    truth.push_back(t);
  }
  return truth;
}

EpisodeResult RunEpisode(const EpisodeOptions& options, const sim::ObjectDatabase& db, const OnStep& on_step) {
  const auto started = Clock::now();
  EpisodeResult result;
  const YAML::Node root = EpisodeConfig(options);
  const auto dds_config = config::Load<dds::DdsConfig>(root, "dds");
  // The observer joins first, so that it sees everything the loop publishes.
  Observer observer(dds_config, options.keep_images);
  auto discovery = std::make_unique<dds::TopicDiscovery>(dds_config);
  LoopComponents loop(options.start, root, dds_config, options.work_dir, LoopComponentNames(options));
  if (auto failure = WaitForLoop(dds_config, discovery, loop, options); !failure.empty()) {
    result.failure = failure;
    return result;
  }
  const auto truth_by = Clock::now() + options.truth_timeout;
  GroundTruthTaker truth(observer.ground_truth);
  if (!truth.Take(Clock::now() + options.latched_truth_wait, result.truth)) result.ground_truth_late = true;

  if (options.before_first_view) options.before_first_view();
  FirstView first_view(observer.go_to, world::LoadWorld(root), options.first_view_repeat);
  StepCollector collector(observer);
  double pending_cost = 0.0;
  auto deadline = Clock::now() + options.step_timeout;
  while (result.steps.size() < static_cast<std::size_t>(options.max_steps) + 1) {
    if (result.steps.empty() && first_view.RepeatIfDue()) ++result.first_view_repeats;
    collector.TakeAvailable();
    nextview_msgs::msg::PlanResult plan;
    if (!observer.plans.WaitTakeOne(plan, kPlanPoll)) {
      result.failure = WhyNoPlan(loop, deadline, options, result.steps.size());
      if (!result.failure.empty()) break;
      continue;
    }
    if (!result.steps.empty() && plan.scene_sequence() == result.steps.back().plan.scene_sequence()) {
      // A plan again from the same model: the robot could not make the move chosen before.
      result.steps.back().plan = plan;
      ++result.replans;
    } else {
      auto step = collector.Collect(plan, static_cast<int>(result.steps.size()) + 1, options.keep_images);
      if (!step) continue;
      step->movement_cost = pending_cost;
      if (result.failure = ScoreStep(*step, truth, truth_by, options, db, result); !result.failure.empty()) break;
      result.steps.push_back(std::move(*step));
      if (on_step) on_step(result.steps.back(), result);
    }
    pending_cost = ChosenCost(plan);
    if (plan.terminate()) {
      result.terminated = true;
      result.satisfied = result.steps.back().scene_model.all_satisfied();
      break;
    }
    deadline = Clock::now() + options.step_timeout;
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - started).count();
  return result;
}

}  // namespace nextview::app
