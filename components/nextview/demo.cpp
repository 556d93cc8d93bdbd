#include "components/nextview/demo.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "common/config/config.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/dds/participant.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/image.hpp"
#include "components/evaluator/plots.hpp"
#include "components/nextview/episode.hpp"
#include "components/recognizer/recognizer_node.hpp"
#include "components/recorder/recorder.hpp"

namespace nextview::app {
namespace {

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

}  // namespace

int RunDemo(const DemoOptions& options) {
  const std::filesystem::path out = options.out_dir;
  std::filesystem::create_directories(out);
  std::ostringstream report;
  const auto say = [&](const std::string& text) {
    std::cout << text << std::flush;
    report << text;
  };
  const auto dds_config = config::Load<dds::DdsConfig>(options.config_root, "dds");

  // The database the camera renders from (built once, then cached): for scoring and plots.
  std::string database_dir;
  if (options.config_root["camera"] && options.config_root["camera"]["database_dir"])
    database_dir = options.config_root["camera"]["database_dir"].as<std::string>();
  const auto db =
      sim::BuildDatabase(sim::kDefaultDatabaseSeed,
                         database_dir.empty() ? sim::DefaultDatabaseDir() : std::filesystem::path(database_dir));
  sim::ViewpointConfig viewpoint_config;
  const auto viewpoints = sim::MakeViewpoints(viewpoint_config);

  if (options.attach) {
    say(
        fmt::format("nextview demo: attached to the components running on DDS domain {} (their own configuration "
                    "decides scene, strategy and exploration)\n",
                    dds_config.domain_id));
  } else {
    say(fmt::format("nextview demo: scene {}, strategy {}{}, components {} on DDS domain {}\n", options.scene,
                    options.strategy, options.explore ? " with exploration of occluded space" : "",
                    options.processes ? "in separate processes" : "in this process", dds_config.domain_id));
  }

  /// Records the whole run; finishes the file however the episode ends.
  struct Recording {
    std::unique_ptr<recorder::Recorder> recorder;
    std::thread thread;
    void Finish() {
      if (!recorder) return;
      recorder->Stop();
      thread.join();
      recorder.reset();
    }
    ~Recording() { Finish(); }
  } recording;
  if (options.record) {
    recorder::RecordOptions record_options;
    record_options.output_path = (out / "demo.mcap").string();
    recording.recorder = std::make_unique<recorder::Recorder>(dds_config, record_options);
    recording.thread = std::thread([&recording] { recording.recorder->Run(); });
  }

  EpisodeOptions episode;
  episode.config_root = YAML::Clone(options.config_root);
  if (options.explore) ApplyExplorationDefaults(episode.config_root);
  episode.domain_id = dds_config.domain_id;
  episode.scene = options.scene;
  episode.strategy = options.strategy;
  episode.max_steps = options.max_steps;
  episode.start = options.attach      ? EpisodeOptions::Start::kAttach
                  : options.processes ? EpisodeOptions::Start::kProcesses
                                      : EpisodeOptions::Start::kThreads;
  if (options.attach) episode.discovery_timeout = std::chrono::seconds(options.attach_timeout_s);
  episode.work_dir = out / "work";
  episode.keep_images = true;
  if (recording.recorder) {
    // The recorder subscribes to each topic as it discovers it: start only once it has
    // stopped finding new ones, so that the first view is in the file too.
    recorder::Recorder* rec = recording.recorder.get();
    episode.before_first_view = [rec] {
      std::size_t seen = rec->subscribed();
      auto still_since = std::chrono::steady_clock::now();
      const auto give_up = still_since + std::chrono::seconds(15);
      while (std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (rec->subscribed() != seen) {
          seen = rec->subscribed();
          still_since = std::chrono::steady_clock::now();
        } else if (seen >= 12 && std::chrono::steady_clock::now() - still_since > std::chrono::milliseconds(1500)) {
          return;
        }
      }
    };
  }
  std::ofstream log(out / "steps.jsonl", std::ios::trunc);
  std::ofstream tables(out / "plan_tables.md", std::ios::trunc);
  tables << "# Plan tables (paper Table II) of the demo run\n\n";
  if (!options.attach) {
    // Built once per machine (minutes): before the loop, whose steps have deadlines.
    say("preparing the recognizer's feature model (cached after the first run)\n");
    recognizer::RecognizerNode::PrepareCaches(episode.config_root);
  }
  const EpisodeResult result = RunEpisode(episode, db, [&](const StepRecord& step, const EpisodeResult& so_far) {
    say(StepText(step, db));
    log << StepJson(step, db) << "\n" << std::flush;
    tables << fmt::format(
        "## Step {} at viewpoint {}\n\n| viewpoint | status | cost | E[h] (nats) | value | reward |\n"
        "|---|---|---|---|---|---|\n",
        step.step, step.viewpoint_id);
    for (const auto& c : step.plan.candidates()) {
      tables << fmt::format(
          "| {}{} | {} | {:.2f} | {:.1f} | {:.1f} | {:.1f} |\n", c.viewpoint_id(),
          c.viewpoint_id() == step.plan.chosen_viewpoint() && !step.plan.terminate() ? " (chosen)" : "",
          c.status() == 0 ? "ok" : c.reason(), c.cost(), c.expected_entropy(), c.value(), c.reward());
    }
    tables << "\n";
    const std::string stem = fmt::format("step{:02d}", step.step);
    SaveImage(out / (stem + "_left.png"), step.left_rgb, step.image_width, step.image_height);
    SaveImage(out / (stem + "_right.png"), step.right_rgb, step.image_width, step.image_height);
    evaluator::PlotView view{
        viewpoints, step.viewpoint_id,
        fmt::format("step {} at viewpoint {}: {} objects, total entropy {:.1f} nats", step.step, step.viewpoint_id,
                    step.scene_model.objects().size(), step.scene_model.total_entropy())};
    evaluator::WriteCovariancePlot(out / (stem + "_model.png"), convert::FromSceneModelMsg(step.scene_model),
                                   so_far.truth, db, view);
  });

  recording.Finish();
  const auto& last = result.steps.empty() ? StepRecord{} : result.steps.back();
  const bool by_criterion =
      result.terminated && result.satisfied && static_cast<int>(result.steps.size()) <= options.max_steps;
  say(fmt::format(
      "\n{} after {} steps in {:.1f} s: movement cost {:.2f}; {} of {} objects recognized (class right and "
      "ADD-S under 10% of the diameter), {} with the right class; {} false hypotheses\n",
      result.terminated ? (by_criterion ? "terminated, every object satisfied," : "stopped at the step limit")
                        : "did NOT terminate",
      result.steps.size(), result.wall_s, result.TotalMovementCost(), last.metrics.recognized,
      last.metrics.true_objects, last.metrics.class_right, last.metrics.false_hypotheses));
  if (!result.failure.empty()) say("failure: " + result.failure + "\n");
  // Every measurement the recognizer sent reached the scene model: one step per measurement,
  // sequence numbers without a gap, each fused into the model the plan was made from.
  std::vector<std::uint64_t> missing;
  std::uint64_t expected = result.steps.empty() ? 0 : result.steps.front().measurement.sequence_number();
  for (const auto& step : result.steps) {
    for (; expected < step.scene_model.measurement_sequence(); ++expected) missing.push_back(expected);
    expected = step.scene_model.measurement_sequence() + 1;
  }
  if (!result.steps.empty()) {
    say(fmt::format("measurements: {} fused by the scene model, sequence {} to {}, {} lost{}\n", result.steps.size(),
                    result.steps.front().scene_model.measurement_sequence(),
                    result.steps.back().scene_model.measurement_sequence(), missing.size(),
                    missing.empty() ? std::string() : fmt::format(" ({})", fmt::join(missing, ", "))));
  }
  if (result.first_view_repeats > 0)
    say(fmt::format("the first view was commanded {} more time(s): no measurement followed (images lost)\n",
                    result.first_view_repeats));
  if (result.ground_truth_late) say("the latched ground truth did not come: taken from the first capture's\n");
  say(fmt::format("report: {}/ (stepNN_left/right.png, stepNN_model.png as Fig. 5, plan_tables.md, steps.jsonl{})\n",
                  out.string(), options.record ? ", demo.mcap" : ""));
  std::ofstream(out / "demo.txt") << report.str();
  return by_criterion && result.failure.empty() && missing.empty() ? 0 : 1;
}

}  // namespace nextview::app
