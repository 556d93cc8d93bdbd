#include "components/nextview/demo.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "common/config/config.hpp"
#include "common/config/section.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/dds/participant.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/image.hpp"
#include "common/world/world.hpp"
#include "components/evaluator/plots.hpp"
#include "components/foxglove_bridge/bridge.hpp"
#include "components/nextview/episode.hpp"
#include "components/recognizer/recognizer_node.hpp"
#include "components/recorder/recorder.hpp"

namespace nextview::app {
namespace {

// The recorder subscribes to each topic as it discovers it: the first view waits until it
// has at least the loop's topics and has found no new one for a while (or gives up), so that
// the first view is in the recording too.
constexpr std::size_t kLoopTopicsAtLeast = 12;
constexpr std::chrono::milliseconds kRecorderPoll{100};
constexpr std::chrono::milliseconds kRecorderSettled{1500};
constexpr std::chrono::seconds kRecorderWaitLimit{15};

std::string ClassName(const sim::ObjectDatabase& db, estimation::ClassId id) {
  const auto* c = db.Find(id);
  return c ? c->name : "class " + std::to_string(id);
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

/// A number JSON can hold (NaN and infinities become null).
std::string JsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }

std::string PlanTable(const nextview_msgs::msg::PlanResult& plan) {
  std::string text = fmt::format("  plan ({}, {:.1f} ms):  viewpoint   cost   E[h] nats   value   reward\n",
                                 plan.strategy(), plan.planning_ms());
  for (const auto& c : plan.candidates()) {
    if (c.status() != nextview_msgs::msg::ViewpointEvaluation_Constants::STATUS_OK) {
      text += fmt::format("{:>30}   {}\n", c.viewpoint_id(), "not evaluated: " + c.reason());
      continue;
    }
    text += fmt::format("{:>30} {:>6.2f} {:>11.1f} {:>7.1f} {:>8.1f}{}\n", c.viewpoint_id(), c.cost(),
                        c.expected_entropy(), c.value(), c.reward(),
                        c.viewpoint_id() == plan.chosen_viewpoint() && !plan.terminate() ? "   <- chosen" : "");
  }
  return text;
}

std::string StepText(const StepRecord& s, const sim::ObjectDatabase& db) {
  const auto& m = s.scene_model;
  int satisfied = 0;
  for (const auto& o : m.objects()) satisfied += o.satisfied();
  std::string text = fmt::format(
      "step {} at viewpoint {}{}: {} detections; scene model: {} objects ({} satisfied), total entropy {:.1f} nats\n",
      s.step, s.viewpoint_id, s.step == 1 ? " (start)" : fmt::format(" (move cost {:.2f})", s.movement_cost),
      s.measurement.detections().size(), m.objects().size(), satisfied, m.total_entropy());
  text += "  true object            found as (P)                  class  pose (ADD-S mm)   entropy  components\n";
  for (const auto& r : s.metrics.objects) {
    std::string found = "-", pose = "-", comps, entropy = "";
    if (r.detected) {
      found = fmt::format("#{} {} ({:.2f})", r.hypothesis_id, ClassName(db, r.map_class_id), r.map_class_probability);
      pose = fmt::format("{} ({:.1f})", r.pose_accurate ? "accurate" : "off", 1000.0 * r.add_s_m);
      for (const auto& o : m.objects()) {
        if (o.instance_id() != r.hypothesis_id) continue;
        entropy = fmt::format("{:.1f}", o.entropy_upper_bound());
        for (const auto& c : o.components())
          comps += fmt::format("{}{} {:.2f}", comps.empty() ? "" : ", ", ClassName(db, c.class_id()), c.weight());
      }
    }
    text += fmt::format("  {:<22} {:<29} {:<6} {:<17} {:>7}  {}\n", r.class_name, found,
                        r.detected ? (r.class_right ? "right" : "WRONG") : "-", pose, entropy, comps);
  }
  if (s.metrics.false_hypotheses > 0) {
    text += fmt::format("  + {} hypotheses that match no true object\n", s.metrics.false_hypotheses);
  }
  text += PlanTable(s.plan);
  text += s.plan.terminate()
              ? fmt::format("  -> terminate ({})\n", m.all_satisfied() ? "every object satisfied" : "step limit")
              : fmt::format("  -> next viewpoint {}\n", s.plan.chosen_viewpoint());
  return text;
}

std::string StepJson(const StepRecord& s, const sim::ObjectDatabase& db) {
  std::string objects;
  for (const auto& r : s.metrics.objects) {
    objects += fmt::format(
        "{}{{\"true_instance\":{},\"class\":{},\"detected\":{},\"hypothesis\":{},\"map_class\":{},\"map_class_p\":{},"
        "\"class_right\":{},\"pose_accurate\":{},\"position_error_m\":{},\"angle_error_rad\":{},\"add_s_m\":{},"
        "\"nees\":{},\"components\":{}}}",
        objects.empty() ? "" : ",", r.true_instance_id, JsonString(r.class_name), r.detected, r.hypothesis_id,
        JsonString(r.detected ? ClassName(db, r.map_class_id) : ""), JsonNumber(r.map_class_probability), r.class_right,
        r.pose_accurate, JsonNumber(r.position_error_m), JsonNumber(r.angle_error_rad), JsonNumber(r.add_s_m),
        JsonNumber(r.nees), r.components);
  }
  std::string candidates;
  for (const auto& c : s.plan.candidates()) {
    candidates += fmt::format(
        "{}{{\"viewpoint\":{},\"status\":{},\"reason\":{},\"cost\":{},\"expected_entropy\":{},"
        "\"value\":{},\"reward\":{}}}",
        candidates.empty() ? "" : ",", c.viewpoint_id(), c.status(), JsonString(c.reason()), JsonNumber(c.cost()),
        JsonNumber(c.expected_entropy()), JsonNumber(c.value()), JsonNumber(c.reward()));
  }
  return fmt::format(
      "{{\"step\":{},\"viewpoint\":{},\"movement_cost\":{},\"detections\":{},\"hypotheses\":{},\"total_entropy\":{},"
      "\"all_satisfied\":{},\"class_detection_rate\":{},\"recognition_rate\":{},\"false_hypotheses\":{},"
      "\"objects\":[{}],\"plan\":{{\"strategy\":{},\"chosen\":{},\"terminate\":{},\"planning_ms\":{},\"candidates\":[{}"
      "]}}}}",
      s.step, s.viewpoint_id, JsonNumber(s.movement_cost), s.measurement.detections().size(),
      s.scene_model.objects().size(), JsonNumber(s.scene_model.total_entropy()), s.scene_model.all_satisfied(),
      JsonNumber(s.metrics.ClassDetectionRate()), JsonNumber(s.metrics.RecognitionRate()), s.metrics.false_hypotheses,
      objects, JsonString(s.plan.strategy()), s.plan.chosen_viewpoint(), s.plan.terminate(),
      JsonNumber(s.plan.planning_ms()), candidates);
}

void SaveImage(const std::filesystem::path& path, const std::vector<std::uint8_t>& rgb, int width, int height) {
  // A step whose images did not reach the observer in time has none (0 x 0): no file.
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<std::size_t>(width) * height * 3) return;
  sim::ImageU8 image(width, height, 3);
  image.data = rgb;
  sim::WritePng(path, image);
}

/// Markdown of the step's plan (the paper's Table II), for plan_tables.md.
std::string PlanTableMarkdown(const StepRecord& step) {
  std::string text = fmt::format(
      "## Step {} at viewpoint {}\n\n| viewpoint | status | cost | E[h] (nats) | value | reward |\n"
      "|---|---|---|---|---|---|\n",
      step.step, step.viewpoint_id);
  for (const auto& c : step.plan.candidates()) {
    text += fmt::format("| {}{} | {} | {:.2f} | {:.1f} | {:.1f} | {:.1f} |\n", c.viewpoint_id(),
                        c.viewpoint_id() == step.plan.chosen_viewpoint() && !step.plan.terminate() ? " (chosen)" : "",
                        c.status() == 0 ? "ok" : c.reason(), c.cost(), c.expected_entropy(), c.value(), c.reward());
  }
  return text + "\n";
}

/// What the demo prints, kept for demo.txt.
class Transcript {
 public:
  void Say(const std::string& text) {
    std::cout << text << std::flush;
    text_ += text;
  }
  void Save(const std::filesystem::path& path) const { std::ofstream(path) << text_; }

 private:
  std::string text_;
};

/// Records the whole run into a file; finishes it however the episode ends.
class Recording {
 public:
  Recording(const dds::DdsConfig& dds_config, const std::filesystem::path& file) {
    recorder::RecordOptions record_options;
    record_options.output_path = file.string();
    recorder_ = std::make_unique<recorder::Recorder>(dds_config, record_options);
    thread_ = std::thread([this] { recorder_->Run(); });
  }
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;
  ~Recording() { Finish(); }
  void Finish() {
    if (!recorder_) return;
    recorder_->Stop();
    thread_.join();
    recorder_.reset();
  }
  /// Waits until the recorder has subscribed to the loop's topics (see kLoopTopicsAtLeast).
  void WaitForSubscriptions() const {
    std::size_t seen = recorder_->subscribed();
    auto still_since = std::chrono::steady_clock::now();
    const auto give_up = still_since + kRecorderWaitLimit;
    while (std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(kRecorderPoll);
      if (recorder_->subscribed() != seen) {
        seen = recorder_->subscribed();
        still_since = std::chrono::steady_clock::now();
      } else if (seen >= kLoopTopicsAtLeast && std::chrono::steady_clock::now() - still_since > kRecorderSettled) {
        return;
      }
    }
  }

 private:
  std::unique_ptr<recorder::Recorder> recorder_;
  std::thread thread_;
};

/// The files of each step in the report folder: steps.jsonl, plan_tables.md, the stereo
/// pair and the Fig. 5 plot.
class StepFiles {
 public:
  StepFiles(const std::filesystem::path& out, const sim::ObjectDatabase& db, const world::ViewpointSet& viewpoints)
      : out_(out), db_(db) {
    for (const auto& vp : viewpoints.viewpoints) {
      const Eigen::Vector3d p = vp.X_world_camera.translation();
      viewpoints_.push_back({vp.id, std::atan2(p.y(), p.x()), vp.X_world_camera});
    }
    tables_ << "# Plan tables (paper Table II) of the demo run\n\n";
  }
  void Write(const StepRecord& step, const std::vector<evaluator::TrueObject>& truth) {
    log_ << StepJson(step, db_) << "\n" << std::flush;
    tables_ << PlanTableMarkdown(step);
    const std::string stem = fmt::format("step{:02d}", step.step);
    SaveImage(out_ / (stem + "_left.png"), step.left_rgb, step.image_width, step.image_height);
    SaveImage(out_ / (stem + "_right.png"), step.right_rgb, step.image_width, step.image_height);
    evaluator::PlotView view{
        viewpoints_, step.viewpoint_id,
        fmt::format("step {} at viewpoint {}: {} objects, total entropy {:.1f} nats", step.step, step.viewpoint_id,
                    step.scene_model.objects().size(), step.scene_model.total_entropy())};
    evaluator::WriteCovariancePlot(out_ / (stem + "_model.png"), convert::FromSceneModelMsg(step.scene_model), truth,
                                   db_, view);
  }

 private:
  std::filesystem::path out_;
  const sim::ObjectDatabase& db_;
  std::vector<sim::Viewpoint> viewpoints_;
  std::ofstream log_{out_ / "steps.jsonl", std::ios::trunc};
  std::ofstream tables_{out_ / "plan_tables.md", std::ios::trunc};
};

std::string Header(const DemoOptions& options, int domain_id) {
  if (options.attach) {
    return fmt::format(
        "nextview demo: attached to the components running on DDS domain {} (their own configuration "
        "decides scene, strategy and exploration)\n",
        domain_id);
  }
  std::string text = fmt::format(
      "nextview demo: scene {}, strategy {}{} (profile {}), components {}{} on DDS domain {}\n", options.scene,
      options.strategy, PlannerExplores(options.config_root) ? " with exploration of occluded space" : "",
      options.profile, options.processes ? "in separate processes" : "in this process",
      options.robot ? ", the camera on the simulated robot" : "", domain_id);
  if (options.view) {
    const auto bridge = config::LoadSection<foxglove::FoxgloveBridge::Config>(options.config_root, "foxglove_bridge");
    text += fmt::format("live view: open Foxglove on ws://{}:{} (layout: deploy/foxglove/nextview.json)\n",
                        bridge.address, bridge.port);
  }
  return text;
}

EpisodeOptions DemoEpisode(const DemoOptions& options, int domain_id, const std::filesystem::path& out,
                           const Recording* recording) {
  EpisodeOptions episode;
  episode.config_root = YAML::Clone(options.config_root);
  episode.domain_id = domain_id;
  episode.scene = options.scene;
  episode.strategy = options.strategy;
  episode.max_steps = options.max_steps;
  episode.robot = options.robot;
  episode.live_view = options.view && !options.attach;
  episode.start = options.attach      ? EpisodeOptions::Start::kAttach
                  : options.processes ? EpisodeOptions::Start::kProcesses
                                      : EpisodeOptions::Start::kThreads;
  if (options.attach) episode.discovery_timeout = std::chrono::seconds(options.attach_timeout_s);
  episode.work_dir = out / "work";
  episode.keep_images = true;
  if (recording) episode.before_first_view = [recording] { recording->WaitForSubscriptions(); };
  return episode;
}

/// Ended by its termination rule: terminated, every object satisfied, within the step limit.
bool TerminatedByCriterion(const EpisodeResult& result, int max_steps) {
  return result.terminated && result.satisfied && static_cast<int>(result.steps.size()) <= max_steps;
}

/// The sequence numbers of measurements the scene model did not fuse: one step per
/// measurement, sequence numbers without a gap, each fused into the model planned from.
std::vector<std::uint64_t> LostMeasurements(const EpisodeResult& result) {
  std::vector<std::uint64_t> missing;
  std::uint64_t expected = result.steps.empty() ? 0 : result.steps.front().measurement.sequence_number();
  for (const auto& step : result.steps) {
    for (; expected < step.scene_model.measurement_sequence(); ++expected) missing.push_back(expected);
    expected = step.scene_model.measurement_sequence() + 1;
  }
  return missing;
}

std::string OutcomeText(const DemoOptions& options, const EpisodeResult& result,
                        const std::vector<std::uint64_t>& missing, const std::filesystem::path& out) {
  const auto& last = result.steps.empty() ? StepRecord{} : result.steps.back();
  std::string text = fmt::format(
      "\n{} after {} steps in {:.1f} s: movement cost {:.2f}; {} of {} objects recognized (class right and "
      "ADD-S under 10% of the diameter), {} with the right class; {} false hypotheses\n",
      result.terminated ? (TerminatedByCriterion(result, options.max_steps) ? "terminated, every object satisfied,"
                                                                            : "stopped at the step limit")
                        : "did NOT terminate",
      result.steps.size(), result.wall_s, result.TotalMovementCost(), last.metrics.recognized,
      last.metrics.true_objects, last.metrics.class_right, last.metrics.false_hypotheses);
  if (result.replans > 0)
    text += fmt::format("{} plan{} made again after a move failed (the plan tables say why)\n", result.replans,
                        result.replans == 1 ? "" : "s");
  if (!result.failure.empty()) text += "failure: " + result.failure + "\n";
  if (!result.steps.empty()) {
    text += fmt::format("measurements: {} fused by the scene model, sequence {} to {}, {} lost{}\n",
                        result.steps.size(), result.steps.front().scene_model.measurement_sequence(),
                        result.steps.back().scene_model.measurement_sequence(), missing.size(),
                        missing.empty() ? std::string() : fmt::format(" ({})", fmt::join(missing, ", ")));
  }
  if (result.first_view_repeats > 0)
    text += fmt::format("the first view was commanded {} more time(s): no measurement followed (images lost)\n",
                        result.first_view_repeats);
  if (result.ground_truth_late) text += "the latched ground truth did not come: taken from the first capture's\n";
  text +=
      fmt::format("report: {}/ (stepNN_left/right.png, stepNN_model.png as Fig. 5, plan_tables.md, steps.jsonl{})\n",
                  out.string(), options.record ? ", demo.mcap" : "");
  return text;
}

}  // namespace

int RunDemo(const DemoOptions& options) {
  const std::filesystem::path out = options.out_dir;
  std::filesystem::create_directories(out);
  Transcript transcript;
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");
  const auto db = LoadSceneDatabase(options.config_root);
  transcript.Say(Header(options, dds_config.domain_id));
  std::optional<Recording> recording;
  if (options.record) recording.emplace(dds_config, out / "demo.mcap");
  const EpisodeOptions episode = DemoEpisode(options, dds_config.domain_id, out, recording ? &*recording : nullptr);
  StepFiles files(out, db, world::LoadViewpoints(world::LoadWorld(options.config_root)));
  if (!options.attach) {
    // Built once per machine (minutes): before the loop, whose steps have deadlines.
    transcript.Say("preparing the recognizer's feature model (cached after the first run)\n");
    recognizer::RecognizerNode::PrepareCaches(episode.config_root);
  }
  const EpisodeResult result = RunEpisode(episode, db, [&](const StepRecord& step, const EpisodeResult& so_far) {
    transcript.Say(StepText(step, db));
    files.Write(step, so_far.truth);
  });
  if (recording) recording->Finish();
  const auto missing = LostMeasurements(result);
  transcript.Say(OutcomeText(options, result, missing, out));
  transcript.Save(out / "demo.txt");
  return TerminatedByCriterion(result, options.max_steps) && result.failure.empty() && missing.empty() ? 0 : 1;
}

}  // namespace nextview::app
