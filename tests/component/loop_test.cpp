// The perception loop end to end: `nextview demo --processes` on
// kitchen-fig4 (camera, recognizer, scene model and planner each in its own process), its
// recording read by Foxglove's readers, the recording replayed into a fresh scene-model
// server, a 3-scene `nextview eval`, the loop on the simulated robot, and a second table after
// a reset. DDS domains 177-182, 224-225.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "common/dds/endpoint.hpp"
#include "components/recorder/mcap.hpp"
#include "dds_test_util.hpp"
#include "nextview_msgs/msg/SceneModelPubSubTypes.h"
#include "process.hpp"

namespace nextview {
namespace {

using test::Process;

const std::string kNextview = NEXTVIEW_BINARY;
std::string Domain(int id) { return "dds.domain_id=" + std::to_string(id); }

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string RunNode(const std::vector<std::string>& args, int* exit_code) {
  std::vector<std::string> argv{NODE_BINARY, std::string(JS_DIR) + "/mcap_check.mjs"};
  argv.insert(argv.end(), args.begin(), args.end());
  Process node(argv);
  *exit_code = node.Wait(std::chrono::seconds(120)).value_or(-1);
  return node.Stdout() + node.Stderr();
}

nextview_msgs::msg::SceneModel DecodeSceneModel(const std::vector<std::uint8_t>& bytes) {
  nextview_msgs::msg::SceneModelPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  nextview_msgs::msg::SceneModel model;
  EXPECT_TRUE(type.deserialize(&payload, &model));
  return model;
}

/// Messages per topic in a recording, and the last scene model in it.
struct Recording {
  std::map<std::string, int> count;
  std::vector<std::uint8_t> last_scene_model;
};
Recording ReadRecording(const std::string& file) {
  Recording r;
  recorder::McapReader reader(file);
  std::map<std::uint16_t, std::string> topics;
  reader.ReadAll([](const auto&) {}, [&](const recorder::McapChannel& c) { topics[c.id] = c.topic; },
                 [&](const recorder::McapMessage& m) {
                   ++r.count[topics[m.channel_id]];
                   if (topics[m.channel_id] == "/scene_model/objects") r.last_scene_model = m.data;
                 });
  return r;
}

/// One demo run, shared by the tests that look at its outputs.
class Loop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = ::testing::TempDir() + "/loop_" + std::to_string(getpid());
    Process demo({kNextview, "demo", "--processes", "--out", out_, "--set", Domain(177)});
    // The first run also builds the recognizer's feature cache (minutes on a loaded 2-core
    // machine: a fresh Debian 12 root took over 300 s so).
    exit_code_ = demo.Wait(std::chrono::seconds(600)).value_or(-1);
    output_ = demo.Stdout() + demo.Stderr();
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(out_); }
  static inline std::string out_, output_;
  static inline int exit_code_ = -1;
};

TEST_F(Loop, ComponentsInSeparateProcessesTerminateWithEveryFoundObjectRight) {
  ASSERT_EQ(exit_code_, 0) << output_;
  const auto steps = Lines(ReadText(out_ + "/steps.jsonl"));
  ASSERT_FALSE(steps.empty()) << output_;
  const std::string& last = steps.back();
  EXPECT_NE(last.find("\"terminate\":true"), std::string::npos) << last;
  EXPECT_NE(last.find("\"all_satisfied\":true"), std::string::npos) << last;
  // Every object of kitchen-fig4 found, with the right class and an accurate pose.
  const auto count = [&](const std::string& needle) {
    int n = 0;
    for (std::size_t at = last.find(needle); at != std::string::npos; at = last.find(needle, at + 1)) ++n;
    return n;
  };
  const int found = count("\"detected\":true");
  std::cout << "kitchen-fig4: " << found << " of 11 objects found, " << count("\"class_right\":true")
            << " with the right class, " << count("\"pose_accurate\":true") << " with an accurate pose, in "
            << steps.size() << " steps" << std::endl;
  EXPECT_EQ(found, 11) << output_;
  EXPECT_EQ(count("\"class_right\":true"), found) << output_;
  EXPECT_EQ(count("\"pose_accurate\":true"), found) << output_;
  EXPECT_NE(output_.find("terminated, every object satisfied"), std::string::npos) << output_;
  EXPECT_NE(output_.find("strategy greedy with exploration of occluded space (profile explore)"), std::string::npos)
      << output_;
  for (int step = 1; step <= static_cast<int>(steps.size()); ++step) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "step%02d", step);
    EXPECT_TRUE(std::filesystem::exists(out_ + "/" + stem + "_left.png")) << stem;
    EXPECT_TRUE(std::filesystem::exists(out_ + "/" + stem + "_model.png")) << stem;
  }
  EXPECT_TRUE(std::filesystem::exists(out_ + "/plan_tables.md"));
}

TEST_F(Loop, RecordingIsReadByFoxglovesReadersWithEveryMessagePublished) {
  ASSERT_EQ(exit_code_, 0) << output_;
  const auto steps = Lines(ReadText(out_ + "/steps.jsonl"));
  const Recording recording = ReadRecording(out_ + "/demo.mcap");
  // One measurement and one plan per step reached the observer; the recorder has each.
  EXPECT_EQ(recording.count.at("/recognizer/measurement"), static_cast<int>(steps.size()));
  int code = 0;
  std::vector<std::string> args{out_ + "/demo.mcap"};
  for (const auto& [topic, count] : recording.count) {
    args.push_back("--expect");
    args.push_back(topic + "=" + std::to_string(count));
  }
  const std::string check = RunNode(args, &code);
  EXPECT_EQ(code, 0) << check;
  for (const char* topic : {"/camera/left/image_raw", "/recognizer/measurement", "/recognizer/points",
                            "/scene_model/objects", "/scene_model/octomap", "/scene_model/markers", "/planner/plan"}) {
    EXPECT_TRUE(recording.count.count(topic)) << topic << " missing from the recording\n" << check;
  }
}

TEST_F(Loop, ReplayIntoAFreshSceneModelServerGivesTheLiveModel) {
  ASSERT_EQ(exit_code_, 0) << output_;
  const Recording recording = ReadRecording(out_ + "/demo.mcap");
  ASSERT_FALSE(recording.last_scene_model.empty());
  const auto live = DecodeSceneModel(recording.last_scene_model);

  const std::string snapshot = out_ + "/replay.snapshot";
  Process server(
      {kNextview, "run", "scene_model", "--set", Domain(178), "--set", "scene_model.snapshot_file=" + snapshot});
  dds::Participant participant(test::DomainConfig(178), "replay_check");
  dds::Reader<nextview_msgs::msg::SceneModel> models(participant, "scene_model/objects",
                                                     dds::Qos::Latched().KeepLast(50));
  Process replay({kNextview, "replay", out_ + "/demo.mcap", "--set", Domain(178), "--topics", "/recognizer/measurement",
                  "--topics", "/recognizer/points", "--topics", "/camera/pose", "--wait-for-readers-s", "20"});
  ASSERT_EQ(replay.Wait(std::chrono::seconds(120)), 0) << replay.Stdout() << replay.Stderr();
  nextview_msgs::msg::SceneModel replayed;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (replayed.measurement_sequence() != live.measurement_sequence() &&
         std::chrono::steady_clock::now() < deadline) {
    models.WaitTakeOne(replayed, std::chrono::milliseconds(200));
  }
  ASSERT_EQ(replayed.measurement_sequence(), live.measurement_sequence()) << server.Stderr();
  ASSERT_EQ(replayed.objects().size(), live.objects().size());
  for (std::size_t i = 0; i < live.objects().size(); ++i) {
    EXPECT_EQ(replayed.objects()[i].instance_id(), live.objects()[i].instance_id());
    EXPECT_EQ(replayed.objects()[i].components(), live.objects()[i].components()) << "object " << i;
    EXPECT_EQ(replayed.objects()[i].entropy_upper_bound(), live.objects()[i].entropy_upper_bound());
  }
  EXPECT_EQ(replayed.total_entropy(), live.total_entropy());
  server.Signal(SIGINT);
  EXPECT_EQ(server.Wait(std::chrono::seconds(10)), 0);
}

/// Processes whose command line mentions `text` (by /proc/<pid>/cmdline).
std::vector<int> ProcessesMentioning(const std::string& text) {
  std::vector<int> pids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = ReadText(entry.path().string() + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(text) != std::string::npos) pids.push_back(std::stoi(name));
  }
  return pids;
}

// Ctrl-C stops `demo --processes` with its components: they run in their own process groups,
// out of the terminal's reach.
TEST(Demo, InProcessesStopsAtASignalWithItsComponents) {
  const std::string out = ::testing::TempDir() + "/nextview_demo_signal_" + std::to_string(getpid());
  std::filesystem::remove_all(out);
  Process demo({kNextview, "demo", "--processes", "--no-record", "--out", out, "--set", Domain(180)});
  const std::string config = out + "/work/loop-config.yaml";  // on every component's command line
  // Minutes only on a machine whose recognizer caches are not built yet.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (ReadText(out + "/steps.jsonl").empty() && std::chrono::steady_clock::now() < deadline &&
         !demo.Wait(std::chrono::milliseconds(200)).has_value()) {
  }
  ASSERT_FALSE(ReadText(out + "/steps.jsonl").empty()) << demo.Stdout() << demo.Stderr();
  EXPECT_EQ(ProcessesMentioning(config).size(), 5u) << "camera, recognizer, scene model, planner, the live view";
  demo.Signal(SIGINT);
  const auto code = demo.Wait(std::chrono::seconds(15));
  ASSERT_TRUE(code.has_value()) << "still running 15 s after SIGINT";
  EXPECT_EQ(*code, 128 + SIGINT);
  EXPECT_NE(demo.Stderr().find("nextview demo: interrupted"), std::string::npos) << demo.Stderr();
  EXPECT_TRUE(ProcessesMentioning(config).empty()) << "a component outlived the demo";
  std::filesystem::remove_all(out);
}

// The evaluation is resumable, so it must stop when asked, although main() blocks the signals
// for the components' runner. Here, not in the cli tests: its first run needs the
// recognizer's caches (minutes on a new machine).
TEST(Eval, StopsAtASignalKeepingTheRunsItFinished) {
  const std::string dir = ::testing::TempDir() + "/nextview_eval_signal_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  Process p({kNextview, "eval", "--scenes", "3", "--strategies", "greedy", "--jobs", "1", "--max-steps", "2", "--out",
             dir, "--set", Domain(179)});
  const auto first_run = dir + "/runs/greedy-000.csv";
  // Minutes only on a machine whose recognizer caches are not built yet.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  while (!std::filesystem::exists(first_run) && std::chrono::steady_clock::now() < deadline &&
         !p.Wait(std::chrono::milliseconds(200)).has_value()) {
  }
  ASSERT_TRUE(std::filesystem::exists(first_run)) << p.Stderr();
  const auto sent = std::chrono::steady_clock::now();
  p.Signal(SIGINT);
  const auto code = p.Wait(std::chrono::seconds(5));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(code.has_value()) << "still running 5 s after SIGINT";
  EXPECT_EQ(*code, 128 + SIGINT);
  EXPECT_LT(seconds, 2.0);
  EXPECT_NE(p.Stderr().find("interrupted; the finished runs are kept"), std::string::npos) << p.Stderr();
  EXPECT_TRUE(std::filesystem::exists(first_run));
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.md")) << "stopped before the end";
  std::filesystem::remove_all(dir);
}

// Another start viewpoint: the episodes take their first view there, and the report says so.
TEST(Eval, StartsAtTheWorldsStartViewpoint) {
  const std::string out = ::testing::TempDir() + "/eval_start_" + std::to_string(getpid());
  std::filesystem::remove_all(out);
  Process eval({kNextview, "eval", "--scenes", "1", "--max-objects", "2", "--strategies", "incremental", "--max-steps",
                "2", "--out", out, "--set", Domain(179), "--set", "world.start_viewpoint=4"});
  // Minutes only on a machine whose recognizer caches are not built yet.
  ASSERT_EQ(eval.Wait(std::chrono::seconds(600)), 0) << eval.Stdout() << eval.Stderr();
  const auto steps = Lines(ReadText(out + "/steps.csv"));
  ASSERT_GE(steps.size(), 2u);
  EXPECT_EQ(steps[1].rfind("incremental,0,", 0), 0u) << steps[1];
  EXPECT_NE(steps[1].find(",1,4,0,0,"), std::string::npos) << "step 1 at viewpoint 4, no cost: " << steps[1];
  EXPECT_NE(ReadText(out + "/report.md").find("start viewpoint 4, step limit 2"), std::string::npos);
  std::filesystem::remove_all(out);
}

/// The viewpoints of an episode's steps and its movement cost, from a demo's steps.jsonl and
/// its transcript.
std::string Tour(const std::string& out) {
  std::string tour;
  for (const auto& step : Lines(ReadText(out + "/steps.jsonl"))) {
    const std::string key = "\"viewpoint\":";
    const auto at = step.find(key);
    if (at == std::string::npos) continue;
    const auto from = at + key.size();
    tour += step.substr(from, step.find_first_of(",}", from) - from) + " ";
  }
  const std::string text = ReadText(out + "/demo.txt");
  const auto cost = text.find("movement cost ");
  return tour + (cost == std::string::npos ? "no cost" : text.substr(cost, text.find(';', cost) - cost));
}

// One table after another: recognizer, scene model and planner keep running, the camera (the
// simulated world) is replaced by one on another table, `nextview reset` starts a new episode,
// and that episode ends as a fresh run of the second table does.
TEST(Reset, TheSecondTableEndsAsAFreshRunOfItDoes) {
  const std::string out = ::testing::TempDir() + "/reset_" + std::to_string(getpid());
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const std::vector<std::string> common{"--profile", "explore", "--set", Domain(224)};
  auto with = [&](std::vector<std::string> argv, const std::vector<std::string>& more) {
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
  };
  Process loop(with({kNextview, "run", "recognizer", "scene_model", "planner"},
                    {"--set", "scene_model.snapshot_file=" + out + "/snapshot"}));
  auto camera_on = [&](const std::string& scene) {
    return std::make_unique<Process>(with(
        {kNextview, "run", "camera"},
        {"--set", "camera.scene=" + scene, "--set", "camera.capture_at_start=false", "--set", "camera.rate_hz=0"}));
  };
  auto attach = [&](const std::string& dir) {
    Process demo({kNextview, "demo", "--attach", "--no-record", "--out", dir, "--set", Domain(224)});
    const auto code = demo.Wait(std::chrono::seconds(400));
    EXPECT_EQ(code, 0) << demo.Stdout() << demo.Stderr();
  };
  auto camera = camera_on("random:3:4");
  attach(out + "/first");
  camera->Signal(SIGTERM);
  ASSERT_TRUE(camera->Wait(std::chrono::seconds(20)));

  ASSERT_FALSE(loop.Wait(std::chrono::milliseconds(0))) << "the loop stopped: " << loop.Stderr();
  Process reset({kNextview, "reset", "--components", "3", "--wait-s", "60", "--set", Domain(224)});
  ASSERT_EQ(reset.Wait(std::chrono::seconds(90)), 0) << reset.Stdout() << reset.Stderr();
  EXPECT_NE(reset.Stdout().find("sent to 3 components"), std::string::npos) << reset.Stdout();
  camera = camera_on("random:5:4");
  attach(out + "/second");

  Process fresh(
      {kNextview, "demo", "--scene", "random:5:4", "--no-record", "--out", out + "/fresh", "--set", Domain(225)});
  ASSERT_EQ(fresh.Wait(std::chrono::seconds(400)), 0) << fresh.Stdout() << fresh.Stderr();
  EXPECT_EQ(Tour(out + "/second"), Tour(out + "/fresh"));
  EXPECT_NE(Tour(out + "/first"), Tour(out + "/second"));
  std::cout << "first table: " << Tour(out + "/first") << "\nsecond table: " << Tour(out + "/second")
            << "\nfresh run of it: " << Tour(out + "/fresh") << std::endl;
  loop.Signal(SIGTERM);
  EXPECT_EQ(loop.Wait(std::chrono::seconds(20)), 0) << loop.Stderr();
  std::filesystem::remove_all(out);
}

// The camera on the simulated robot, every component in its own process: moves take time,
// poses come on /tf, and a refused viewpoint and one the robot never reaches are planned
// around, reported in the plans, and the loop still terminates with every object found.
TEST(Demo, OnTheSimulatedRobotPlansAroundARefusedAndALostMove) {
  const std::string out = ::testing::TempDir() + "/robot_" + std::to_string(getpid());
  std::filesystem::remove_all(out);
  Process demo({kNextview, "demo", "--robot", "--processes", "--no-record", "--out", out, "--set", Domain(182), "--set",
                "robot_sim.refuse_viewpoints=[\"5\"]", "--set", "robot_sim.stall_viewpoints=[\"7\"]", "--set",
                "planner.move_timeout_s=5"});
  ASSERT_EQ(demo.Wait(std::chrono::seconds(600)), 0) << demo.Stdout() << demo.Stderr();
  const std::string text = demo.Stdout();
  EXPECT_NE(text.find("the camera on the simulated robot"), std::string::npos) << text;
  EXPECT_NE(text.find("terminated, every object satisfied"), std::string::npos) << text;
  EXPECT_NE(text.find("11 of 11 objects recognized"), std::string::npos) << text;
  EXPECT_NE(text.find("5   not evaluated: move failed: refused"), std::string::npos) << text;
  EXPECT_NE(text.find("7   not evaluated: no arrival within 5 s"), std::string::npos) << text;
  EXPECT_NE(text.find("2 plans made again after a move failed"), std::string::npos) << text;
  const std::string tour = Tour(out);
  EXPECT_EQ(tour.find(" 5 "), std::string::npos) << tour;
  EXPECT_EQ(tour.find(" 7 "), std::string::npos) << tour;
  std::cout << "on the robot, 5 refused and 7 never reached: " << tour << std::endl;
  std::filesystem::remove_all(out);
}

/// Splits a CSV line at its commas.
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) f.push_back(field);
  return f;
}

// Every true object at every step: as many lines as the steps' objects, and they agree with
// the steps' rates (a scene of n objects, k recognised: k of its n lines say so).
void ExpectObjectsAgreeWithSteps(const std::string& out) {
  const auto steps = Lines(ReadText(out + "/steps.csv"));
  const auto objects = Lines(ReadText(out + "/objects.csv"));
  ASSERT_GE(objects.size(), 2u);
  EXPECT_EQ(objects[0],
            "strategy,scene_index,step,true_instance,class,detected,class_right,pose_accurate,position_error_m,"
            "angle_error_rad,add_s_m,diameter_m,nees,components,map_class_probability");
  std::map<std::string, std::pair<int, int>> of_step;  // "strategy,scene,step" -> (objects, recognised)
  for (std::size_t i = 1; i < objects.size(); ++i) {
    const auto f = Fields(objects[i]);
    ASSERT_EQ(f.size(), 15u) << objects[i];
    auto& [n, recognised] = of_step[f[0] + "," + f[1] + "," + f[2]];
    ++n;
    recognised += f[7] == "1";
  }
  EXPECT_EQ(of_step.size(), steps.size() - 1) << "every step has its objects";
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const auto f = Fields(steps[i]);
    ASSERT_GE(f.size(), 9u);
    const auto it = of_step.find(f[0] + "," + f[1] + "," + f[3]);
    ASSERT_NE(it, of_step.end()) << steps[i];
    EXPECT_NEAR(std::stod(f[8]), double(it->second.second) / it->second.first, 1e-9) << steps[i];
  }
}

// The evaluation's targets, each judged: met or missed, with the paired figures.
void ExpectTargetsJudged(const std::string& report) {
  const auto section = report.find("## Targets");
  ASSERT_NE(section, std::string::npos) << report;
  const std::string targets = report.substr(section, report.find("## Paired tests") - section);
  for (const char* target :
       {"| greedy takes fewer steps than incremental, p < 0.05 |",
        "| incremental takes fewer steps than random, p < 0.05 |", "| greedy's movement cost is below incremental's |",
        "| greedy's movement cost is below random's |",
        "| greedy's recognition rate is at least incremental's at steps 2, 3 and 4 |",
        "| greedy's recognition rate is at least random's at steps 2, 3 and 4 |",
        "| greedy terminates in at least 95% of its runs |", "| the whole evaluation takes at most 60 minutes |"})
    EXPECT_NE(targets.find(target), std::string::npos) << target << "\n" << targets;
  EXPECT_NE(targets.find("(3 scenes; the targets are set for the default 80)"), std::string::npos) << targets;
  int judged = 0;
  for (const auto& line : Lines(targets))
    if (line.starts_with("| greedy") || line.starts_with("| incremental") || line.starts_with("| the whole")) {
      EXPECT_TRUE(line.ends_with("| met |") || line.ends_with("| **missed** |")) << line;
      ++judged;
    }
  EXPECT_EQ(judged, 8) << targets;
}

/// The report from its summary on: what the runs decide, not the timing above it.
std::string ReportTables(const std::string& out) {
  const std::string report = ReadText(out + "/report.md");
  return report.substr(report.find("## Summary"));
}

// Resumable: a second run keeps all nine, and computes from them exactly what the first did
// (the tables after the timing), but for the time target: judged on the first, which ran
// them all, and not on the second, which says why.
void ExpectResumeComputesTheSame(const std::string& out) {
  const std::string time_row = "| the whole evaluation takes at most 60 minutes |";
  const std::string not_timed = " (the time is not judged: 9 runs were kept from before)";
  std::string first_tables = ReportTables(out);
  const auto time = first_tables.find(time_row);
  ASSERT_NE(time, std::string::npos) << first_tables;
  first_tables.erase(time, first_tables.find('\n', time) + 1 - time);
  const std::string first_runs = ReadText(out + "/runs.csv"), first_steps = ReadText(out + "/steps.csv"),
                    first_objects = ReadText(out + "/objects.csv"), first_summary = ReadText(out + "/summary.csv");
  Process again({kNextview, "eval", "--scenes", "3", "--max-objects", "3", "--out", out, "--set", Domain(179)});
  ASSERT_EQ(again.Wait(std::chrono::seconds(120)), 0) << again.Stderr();
  EXPECT_NE(again.Stderr().find("9 kept"), std::string::npos) << again.Stderr();
  std::string second_tables = ReportTables(out);
  EXPECT_EQ(second_tables.find(time_row), std::string::npos) << second_tables;
  const auto note = second_tables.find(not_timed);
  ASSERT_NE(note, std::string::npos) << second_tables;
  second_tables.erase(note, not_timed.size());
  EXPECT_EQ(second_tables, first_tables);
  EXPECT_EQ(ReadText(out + "/runs.csv"), first_runs);
  EXPECT_EQ(ReadText(out + "/steps.csv"), first_steps);
  EXPECT_EQ(ReadText(out + "/objects.csv"), first_objects);
  EXPECT_EQ(ReadText(out + "/summary.csv"), first_summary);
}

// The folder records what decided its runs; other settings are refused before anything is
// run or written, naming what differs (the DDS domain is not among them).
void ExpectOtherSettingsRefused(const std::string& out) {
  const std::string first_runs = ReadText(out + "/runs.csv");
  const std::string settings = ReadText(out + "/settings.txt");
  EXPECT_NE(settings.find("eval.seed=1\n"), std::string::npos) << settings;
  EXPECT_NE(settings.find("eval.max_objects=3\n"), std::string::npos) << settings;
  EXPECT_NE(settings.find("eval.profile=explore\n"), std::string::npos) << settings;
  EXPECT_EQ(settings.find("dds."), std::string::npos) << settings;
  const auto code = settings.find("eval.code=");
  ASSERT_NE(code, std::string::npos) << settings;
  EXPECT_EQ(settings.find_first_not_of("0123456789abcdef", code + 10), code + 26) << settings;  // 16 hex digits
  Process other({kNextview, "eval", "--scenes", "3", "--max-objects", "3", "--out", out, "--set", Domain(179), "--set",
                 "planner.alpha=2"});
  ASSERT_EQ(other.Wait(std::chrono::seconds(60)), 2) << other.Stderr();
  EXPECT_NE(other.Stderr().find("other settings"), std::string::npos) << other.Stderr();
  EXPECT_NE(other.Stderr().find("now planner.alpha=2"), std::string::npos) << other.Stderr();
  Process more({kNextview, "eval", "--scenes", "3", "--max-objects", "4", "--out", out, "--set", Domain(179)});
  ASSERT_EQ(more.Wait(std::chrono::seconds(60)), 2) << more.Stderr();
  EXPECT_NE(more.Stderr().find("was eval.max_objects=3"), std::string::npos) << more.Stderr();
  EXPECT_NE(more.Stderr().find("now eval.max_objects=4"), std::string::npos) << more.Stderr();
  // Another build (one byte more in the executable) made none of these runs.
  const std::string rebuilt = out + "/nextview_rebuilt";
  std::filesystem::copy_file(kNextview, rebuilt);
  std::ofstream(rebuilt, std::ios::app | std::ios::binary) << '\0';
  Process other_build({rebuilt, "eval", "--scenes", "3", "--max-objects", "3", "--out", out, "--set", Domain(179)});
  ASSERT_EQ(other_build.Wait(std::chrono::seconds(60)), 2) << other_build.Stderr();
  EXPECT_NE(other_build.Stderr().find("was eval.code="), std::string::npos) << other_build.Stderr();
  EXPECT_EQ(ReadText(out + "/runs.csv"), first_runs);
  EXPECT_EQ(ReadText(out + "/settings.txt"), settings);
}

TEST(Eval, ThreeScenesWriteEveryOutputAndResume) {
  const std::string out = ::testing::TempDir() + "/eval_" + std::to_string(getpid());
  Process eval(
      {kNextview, "eval", "--scenes", "3", "--max-objects", "3", "--jobs", "2", "--out", out, "--set", Domain(179)});
  ASSERT_EQ(eval.Wait(std::chrono::seconds(600)), 0) << eval.Stdout() << eval.Stderr();
  const auto summary = Lines(ReadText(out + "/summary.csv"));
  ASSERT_EQ(summary.size(), 4u);
  EXPECT_EQ(summary[0].rfind("strategy,runs,failed_runs,mean_steps,steps_ci95,mean_cost,cost_ci95,termination_rate", 0),
            0u)
      << summary[0];
  EXPECT_EQ(summary[1].rfind("greedy,3,0,", 0), 0u) << summary[1];
  const auto runs = Lines(ReadText(out + "/runs.csv"));
  EXPECT_EQ(runs.size(), 10u);
  const auto steps = Lines(ReadText(out + "/steps.csv"));
  EXPECT_EQ(steps[0].rfind("strategy,scene_index,scene,step,viewpoint,movement_cost", 0), 0u);
  ASSERT_NO_FATAL_FAILURE(ExpectObjectsAgreeWithSteps(out));
  for (const char* file :
       {"fig6a_steps.png", "fig6b_cost.png", "fig7a_termination.png", "fig7b_rates.png", "report.md"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << file;
  const std::string report = ReadText(out + "/report.md");
  EXPECT_NE(report.find("Wilcoxon"), std::string::npos);
  EXPECT_NE(report.find("profile explore (deploy/config/explore.yaml)"), std::string::npos) << report;
  ASSERT_NO_FATAL_FAILURE(ExpectTargetsJudged(report));
  ASSERT_NO_FATAL_FAILURE(ExpectResumeComputesTheSame(out));
  ASSERT_NO_FATAL_FAILURE(ExpectOtherSettingsRefused(out));
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace nextview
