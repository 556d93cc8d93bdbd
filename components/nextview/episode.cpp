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
#include "components/nextview/children.hpp"
#include "components/nextview/registry.hpp"
#include "nextview_msgs/msg/GroundTruth.h"
#include "nextview_msgs/msg/ViewpointCommand.h"
#include "sensor_msgs/msg/Image.h"

namespace nextview::app {
namespace {

const std::vector<std::string> kLoopComponents = {"camera", "recognizer", "scene_model", "planner"};

/// The loop's components as threads of this process, sharing one participant.
class InProcessComponents {
 public:
  InProcessComponents(const YAML::Node& root, const dds::DdsConfig& dds_config)
      : participant_(dds_config, "nextview_loop"), context_{participant_, root} {
    for (const auto& name : kLoopComponents) {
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
  ChildProcesses(const YAML::Node& root, const std::filesystem::path& work_dir) {
    const std::string config_path = (work_dir / "loop-config.yaml").string();
    {
      std::ofstream file(config_path);
      file << YAML::Dump(root) << "\n";
    }
    for (const auto& name : kLoopComponents) {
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

int Count(const std::vector<dds::DiscoveredTopic>& topics, const std::string& ros_topic, bool writers) {
  int n = 0;
  for (const auto& t : topics) {
    if (dds::ToRosTopicName(t.dds_name) == "/" + ros_topic) n += writers ? t.writers : t.readers;
  }
  return n;
}

}  // namespace

double EpisodeResult::TotalMovementCost() const {
  double total = 0.0;
  for (const auto& s : steps) total += s.movement_cost;
  return total;
}

int StartViewpoint(const YAML::Node& config_root) {
  if (config_root["camera"] && config_root["camera"]["viewpoint_start_viewpoint"])
    return config_root["camera"]["viewpoint_start_viewpoint"].as<int>();
  return sim::ViewpointConfig{}.start_viewpoint;
}

void ApplyExplorationDefaults(YAML::Node& config_root) {
  static const std::pair<const char*, const char*> kDefaults[] = {{"exploration_weight", "2000"},
                                                                  {"explore_until_m3", "0.003"},
                                                                  {"exploration_reveal_depth_m", "0.04"},
                                                                  {"value_below_threshold", "false"},
                                                                  {"exploration_tour", "true"},
                                                                  {"tour_deep_share", "0.5"},
                                                                  {"tour_hedge", "true"}};
  for (const auto& [key, value] : kDefaults)
    if (!config_root["planner"] || !config_root["planner"][key])
      config::ApplyOverride(config_root, std::string("planner.") + key + "=" + value);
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

EpisodeResult RunEpisode(const EpisodeOptions& options, const sim::ObjectDatabase& db,
                         const std::function<void(const StepRecord&, const EpisodeResult&)>& on_step) {
  const auto started = std::chrono::steady_clock::now();
  EpisodeResult result;
  YAML::Node root = YAML::Clone(options.config_root);
  if (!root || !root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  std::filesystem::create_directories(options.work_dir);
  config::ApplyOverride(root, "dds.domain_id=" + std::to_string(options.domain_id));
  config::ApplyOverride(root, "camera.scene=" + options.scene);
  // The first view is the observer's command, so that no image goes out before every
  // component listens.
  config::ApplyOverride(root, "camera.capture_at_start=false");
  config::ApplyOverride(root, "planner.strategy=" + options.strategy);
  config::ApplyOverride(root, "planner.max_steps=" + std::to_string(options.max_steps));
  config::ApplyOverride(root, "scene_model.snapshot_file=" + (options.work_dir / "scene_model.snapshot").string());
  std::filesystem::remove(options.work_dir / "scene_model.snapshot");
  const auto dds_config = config::Load<dds::DdsConfig>(root, "dds");

  // The observer joins first, so that it sees everything the loop publishes.
  dds::Participant participant(dds_config, "nextview_observer");
  dds::Reader<nextview_msgs::msg::GroundTruth> ground_truth(participant, "sim/ground_truth", dds::Qos::Latched());
  dds::Reader<nextview_msgs::msg::Measurement> measurements(participant, "recognizer/measurement",
                                                            dds::Qos::Default().KeepLast(50));
  dds::Reader<nextview_msgs::msg::SceneModel> scene_models(participant, "scene_model/objects",
                                                           dds::Qos::Latched().KeepLast(50));
  dds::Reader<nextview_msgs::msg::PlanResult> plans(participant, "planner/plan", dds::Qos::Default().KeepLast(50));
  std::unique_ptr<dds::Reader<sensor_msgs::msg::Image>> left, right;
  if (options.keep_images) {
    left = std::make_unique<dds::Reader<sensor_msgs::msg::Image>>(participant, "camera/left/image_raw",
                                                                  dds::Qos::Default().KeepLast(4));
    right = std::make_unique<dds::Reader<sensor_msgs::msg::Image>>(participant, "camera/right/image_raw",
                                                                   dds::Qos::Default().KeepLast(4));
  }
  dds::Writer<nextview_msgs::msg::ViewpointCommand> go_to(participant, "camera/goto");
  auto discovery = std::make_unique<dds::TopicDiscovery>(dds_config);

  std::unique_ptr<InProcessComponents> threads;
  std::unique_ptr<ChildProcesses> children;
  if (options.start == EpisodeOptions::Start::kProcesses) {
    children = std::make_unique<ChildProcesses>(root, options.work_dir);
  } else if (options.start == EpisodeOptions::Start::kThreads) {
    threads = std::make_unique<InProcessComponents>(root, dds_config);
  }
  const auto failure = [&]() -> std::string {
    if (children) return children->failure();
    return threads ? threads->failure() : std::string();
  };

  // Ready when every link of the loop is matched: images reach the recognizer, measurements
  // the scene model, scene models the planner, and the planner and we can command the camera.
  const auto ready_by = std::chrono::steady_clock::now() + options.discovery_timeout;
  auto rejoin_at = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (true) {
    if (std::chrono::steady_clock::now() > rejoin_at) {
      // Seen with Fast DDS 2.9's discovery server when the server and its clients start at
      // the same moment: an early super client never hears of some endpoints, while one that
      // joins later hears of all. Join again every 10 s until the loop is complete.
      discovery = std::make_unique<dds::TopicDiscovery>(dds_config);
      rejoin_at = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    }
    const auto topics = discovery->Topics();
    const int image_readers = Count(topics, "camera/left/image_raw", false) - (options.keep_images ? 1 : 0);
    if (image_readers >= 1 && Count(topics, "camera/right/image_raw", false) >= 1 &&
        Count(topics, "recognizer/measurement", false) >= 2 && Count(topics, "scene_model/objects", false) >= 2 &&
        Count(topics, "camera/goto", true) >= 2 && Count(topics, "camera/goto", false) >= 1 &&
        Count(topics, "planner/plan", true) >= 1)
      break;
    if (auto f = failure(); !f.empty()) {
      result.failure = f;
      return result;
    }
    if (std::chrono::steady_clock::now() > ready_by) {
      result.failure = "the loop's components did not discover each other within " +
                       std::to_string(options.discovery_timeout.count()) + " s";
      return result;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The camera latches the ground truth at its start and writes it again with every capture:
  // rarely (about 1 episode in 500) the latched sample never arrives, and then a capture's
  // brings it. Up to 120 s in all, as before the captures wrote it.
  const auto truth_give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::optional<nextview_msgs::msg::GroundTruth> truth;
  const auto take_truth = [&](std::chrono::steady_clock::time_point until) {
    if (!truth) {
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      truth = ground_truth.WaitTakeOne(std::max(wait, std::chrono::milliseconds(0)));
      if (truth) result.truth = TrueObjectsFromMsg(truth->objects());
    }
    return truth.has_value();
  };
  if (!take_truth(std::chrono::steady_clock::now() + std::chrono::seconds(20))) result.ground_truth_late = true;

  if (options.before_first_view) options.before_first_view();
  // The first view: the start viewpoint (the camera is already there; this takes the picture).
  nextview_msgs::msg::ViewpointCommand command;
  component::StampNow(command.header().stamp());
  command.header().frame_id("world");
  command.sequence_number(1);
  command.viewpoint_id(static_cast<std::uint32_t>(StartViewpoint(root)));
  go_to.Write(command);

  std::map<std::uint64_t, nextview_msgs::msg::Measurement> measurement_by_sequence;
  std::map<std::uint64_t, nextview_msgs::msg::SceneModel> model_by_sequence;
  std::vector<sensor_msgs::msg::Image> left_images, right_images;
  double pending_cost = 0.0;
  auto deadline = std::chrono::steady_clock::now() + options.step_timeout;
  // The first view's images can be lost (a reader matched a moment after the capture): ask
  // again while no plan has come. Later views are the planner's to repeat (command_repeat_s).
  auto ask_again_at = std::chrono::steady_clock::now() + options.first_view_repeat;
  while (result.steps.size() < static_cast<std::size_t>(options.max_steps) + 1) {
    if (result.steps.empty() && std::chrono::steady_clock::now() > ask_again_at) {
      component::StampNow(command.header().stamp());
      go_to.Write(command);  // the same command (sequence 1) again
      ++result.first_view_repeats;
      ask_again_at = std::chrono::steady_clock::now() + options.first_view_repeat;
    }
    measurements.TakeAll([&](const auto& m, const auto&) { measurement_by_sequence[m.sequence_number()] = m; });
    scene_models.TakeAll([&](const auto& m, const auto&) { model_by_sequence[m.sequence_number()] = m; });
    if (left) left->TakeAll([&](const auto& m, const auto&) { left_images.push_back(m); });
    if (right) right->TakeAll([&](const auto& m, const auto&) { right_images.push_back(m); });
    nextview_msgs::msg::PlanResult plan;
    if (!plans.WaitTakeOne(plan, std::chrono::milliseconds(100))) {
      if (auto f = failure(); !f.empty()) {
        result.failure = f;
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        result.failure = "no plan within " + std::to_string(options.step_timeout.count() / 1000) + " s of step " +
                         std::to_string(result.steps.size() + 1);
        break;
      }
      continue;
    }
    // The scene model the plan was made from, and the measurement behind it (they may still
    // be in flight to us: wait briefly).
    for (int i = 0; i < 50 && !model_by_sequence.count(plan.scene_sequence()); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      scene_models.TakeAll([&](const auto& m, const auto&) { model_by_sequence[m.sequence_number()] = m; });
    }
    const auto model_it = model_by_sequence.find(plan.scene_sequence());
    if (model_it == model_by_sequence.end()) continue;  // a plan from before the first view
    const auto& model = model_it->second;
    if (model.measurement_sequence() == 0) continue;
    for (int i = 0; i < 50 && !measurement_by_sequence.count(model.measurement_sequence()); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      measurements.TakeAll([&](const auto& m, const auto&) { measurement_by_sequence[m.sequence_number()] = m; });
    }
    StepRecord step;
    step.step = static_cast<int>(result.steps.size()) + 1;
    step.scene_model = model;
    step.plan = plan;
    step.movement_cost = pending_cost;
    if (auto it = measurement_by_sequence.find(model.measurement_sequence()); it != measurement_by_sequence.end()) {
      step.measurement = it->second;
      step.viewpoint_id = it->second.viewpoint_id();
    }
    if (options.keep_images) {
      // The pair the measurement came from (same stamp); it may still be on its way to us.
      const auto& stamp = step.measurement.header().stamp();
      const auto same_stamp = [&](const sensor_msgs::msg::Image& image) {
        return image.header().stamp().sec() == stamp.sec() && image.header().stamp().nanosec() == stamp.nanosec();
      };
      const sensor_msgs::msg::Image* l = nullptr;
      const sensor_msgs::msg::Image* r = nullptr;
      for (int i = 0; i < 100; ++i) {
        left->TakeAll([&](const auto& m, const auto&) { left_images.push_back(m); });
        right->TakeAll([&](const auto& m, const auto&) { right_images.push_back(m); });
        const auto lit = std::find_if(left_images.rbegin(), left_images.rend(), same_stamp);
        const auto rit = std::find_if(right_images.rbegin(), right_images.rend(), same_stamp);
        l = lit == left_images.rend() ? nullptr : &*lit;
        r = rit == right_images.rend() ? nullptr : &*rit;
        if (l && r) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (l && r) {
        step.image_width = static_cast<int>(l->width());
        step.image_height = static_cast<int>(l->height());
        step.left_rgb = l->data();
        step.right_rgb = r->data();
      }
      // Keep only the newest few: the next step's pair is newer.
      while (left_images.size() > 4) left_images.erase(left_images.begin());
      while (right_images.size() > 4) right_images.erase(right_images.begin());
    }
    if (!take_truth(truth_give_up)) {
      result.failure = "no ground truth from the camera within 120 s (neither latched at its start nor with a capture)";
      break;
    }
    try {
      step.metrics = evaluator::Evaluate(convert::FromSceneModelMsg(model), result.truth, db);
    } catch (const std::exception& e) {
      result.failure = std::string("the scene model of step ") + std::to_string(step.step) + " is invalid: " + e.what();
      break;
    }
    pending_cost = 0.0;
    for (const auto& c : plan.candidates()) {
      if (c.viewpoint_id() == plan.chosen_viewpoint()) pending_cost = c.cost();
    }
    result.steps.push_back(std::move(step));
    if (on_step) on_step(result.steps.back(), result);
    if (plan.terminate()) {
      result.terminated = true;
      result.satisfied = model.all_satisfied();
      break;
    }
    deadline = std::chrono::steady_clock::now() + options.step_timeout;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace nextview::app
