// bench_scene_model: the scene-model server's figures.
//  1. update latency with 10 objects: the core alone (Apply), and over DDS (a Measurement
//     written on one participant -> the SceneModel taken on it, the node on a second
//     participant in this process), without and with the snapshot file;
//  2. OctoMap insertion of one stereo-sized cloud: kitchen-fig4 rendered from the 8
//     viewpoints (ground-truth depth, 640x480, stereo depth noise, 5 mm voxel filter, as an
//     SGBM cloud would be after filtering), at the configured resolution;
//  3. memory of the map after the 8 views.
//
//   bench_scene_model [--updates N] [--db DIR] [--no-dds] [--no-octomap] [--snapshot-dir DIR]
//                     [--resolution M] [--runner PATH]
//
// --runner names the node executable for the cross-process figure (default: the
// nextview_scene_model_runner built beside this; '' skips it).
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <unordered_set>

#include "common/convert/msg_convert.hpp"
#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"
#include "components/scene_model/node.hpp"
#include "fixtures.hpp"
#include "process.hpp"

namespace {

namespace dds = nextview::dds;
namespace sim = nextview::sim;
namespace convert = nextview::convert;
namespace component = nextview::component;
namespace estimation = nextview::estimation;
namespace scene_model = nextview::scene_model;
using Clock = std::chrono::steady_clock;
double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<std::size_t>(p * v.size()))];
}

/// 10 objects on the table; each measurement sees all of them with 1 cm / 0.05 rad noise.
struct Script {
  std::vector<std::pair<estimation::ClassId, Eigen::Vector3d>> objects;
  std::mt19937_64 rng{42};
  std::vector<Eigen::Isometry3d> cameras;
  Script() {
    const char* names[10] = {"salt_box",       "ham_tin",         "tea_green",          "tea_black",
                             "chocolate_milk", "soup_can_tomato", "jam_tin_strawberry", "soup_box_green",
                             "soup_box_red",   "soup_can_pea"};
    for (int i = 0; i < 10; ++i) {
      const double a = 2 * M_PI * i / 10;
      objects.push_back({scene_model::testing::ClassIdOf(names[i]), {0.3 * std::cos(a), 0.25 * std::sin(a), 0.06}});
    }
    for (const auto& v : sim::MakeViewpoints({})) cameras.push_back(v.X_world_camera);
  }
  std::vector<estimation::Detection> Detections() {
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<estimation::Detection> out;
    for (const auto& [id, p] : objects)
      out.push_back(scene_model::testing::MakeDetection({{id, 1.0}}, p + 0.01 * Eigen::Vector3d(n(rng), n(rng), n(rng)),
                                                        {0.0, 0.0, 0.5 + 0.05 * n(rng)}, 0.01, 0.05));
    return out;
  }
};

void CoreLatency(int updates) {
  scene_model::SceneModelServer server{scene_model::ServerConfig{}};
  Script script;
  std::vector<double> ms;
  for (int i = 0; i < updates; ++i) {
    scene_model::Observation o;
    o.sequence = static_cast<std::uint64_t>(i + 1);
    o.X_world_camera = script.cameras[static_cast<std::size_t>(i % 8)];  // moves: transition each time
    o.detections = script.Detections();
    const auto t = Clock::now();
    const auto r = server.Apply(o);
    if (i > 0) ms.push_back(Ms(Clock::now() - t));
    if (!r.applied || !r.rejections.empty()) std::fprintf(stderr, "update %d rejected\n", i);
  }
  std::printf(
      "core update, 10 objects x 10 detections (transition, association, Bayes, reduction): median %.3f ms, "
      "p90 %.3f ms, %zu updates, %zu objects\n",
      Median(ms), Percentile(ms, 0.9), ms.size(), server.scene().objects.size());
}

/// Measurement written -> SceneModel taken, `updates` times; the first one (discovery,
/// allocations) is left out. @return the latencies in ms.
std::vector<double> TimeUpdates(dds::Participant& participant, int updates) {
  dds::Writer<nextview_msgs::msg::Measurement> writer(participant, "recognizer/measurement");
  dds::Reader<nextview_msgs::msg::SceneModel> reader(participant, "scene_model/objects", dds::Qos::Latched());
  writer.WaitForMatched(1, std::chrono::seconds(20));
  reader.WaitForMatched(1, std::chrono::seconds(20));
  Script script;
  std::vector<double> ms;
  nextview_msgs::msg::SceneModel model;
  for (int i = 0; i < updates; ++i) {
    nextview_msgs::msg::Measurement m;
    m.header().frame_id("world");
    m.sequence_number(static_cast<std::uint64_t>(i + 1));
    m.camera_pose(convert::ToPoseMsg(script.cameras[static_cast<std::size_t>(i % 8)]));
    for (const auto& d : script.Detections()) m.detections().push_back(convert::ToDetectionMsg(d, 50, 60));
    const auto t = Clock::now();
    writer.Write(m);
    bool got = false;
    while (!got && reader.WaitTakeOne(model, std::chrono::milliseconds(5000)))
      got = model.measurement_sequence() == m.sequence_number();
    if (!got) {
      std::fprintf(stderr, "no SceneModel for measurement %d\n", i + 1);
      break;
    }
    if (i > 0) ms.push_back(Ms(Clock::now() - t));
  }
  return ms;
}

dds::DdsConfig BenchDomain() {
  dds::DdsConfig config;
  config.domain_id = 228;  // the task assigned 250-259; Fast DDS allows up to 232
  config.profiles_file.clear();
  return config;
}

/// The node on a second participant in this process.
void DdsLatency(int updates, const std::string& snapshot_dir, bool fsync) {
  dds::Participant node_participant(BenchDomain(), "bench_scene_model_node");
  dds::Participant participant(BenchDomain(), "bench_scene_model");
  YAML::Node root;
  if (!snapshot_dir.empty()) {
    std::filesystem::create_directories(snapshot_dir);
    const auto file = std::filesystem::path(snapshot_dir) / "bench_model.txt";
    std::filesystem::remove(file);
    root["scene_model"]["snapshot_file"] = file.string();
    root["scene_model"]["snapshot_fsync"] = fsync;
  }
  component::Context context{node_participant, root};
  scene_model::SceneModelNode node("scene_model", context);
  std::thread thread([&] { node.Run(); });
  const auto ms = TimeUpdates(participant, updates);
  node.Stop();
  thread.join();
  std::printf(
      "DDS update, 10 objects, node in this process (Measurement written -> SceneModel taken, 2 "
      "participants, markers on, snapshot %s%s): median %.3f ms, p90 %.3f ms, %zu updates\n",
      snapshot_dir.empty() ? "off" : snapshot_dir.c_str(), fsync ? " with fsync" : "", Median(ms), Percentile(ms, 0.9),
      ms.size());
}

/// The node in a child process (`runner CONFIG`), as deployed.
void DdsLatencyChild(int updates, const std::string& runner) {
  const auto dir = std::filesystem::temp_directory_path() / ("bench_scene_model_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "config.yaml");
    out << "dds:\n  domain_id: " << BenchDomain().domain_id << "\n  profiles_file: \"\"\n"
        << "scene_model:\n  snapshot_file: " << (dir / "model.txt").string() << "\n";
  }
  dds::Participant participant(BenchDomain(), "bench_scene_model");
  std::vector<double> ms;
  std::fflush(stdout);  // the fork would copy unwritten output into the child
  {
    nextview::test::Process child({runner, (dir / "config.yaml").string()});
    ms = TimeUpdates(participant, updates);
    child.Signal(SIGINT);
    child.Wait(std::chrono::seconds(10));
  }
  std::filesystem::remove_all(dir);
  std::printf(
      "DDS update, 10 objects, node in another process (snapshot on, no fsync): median %.3f ms, p90 %.3f ms, "
      "%zu updates\n",
      Median(ms), Percentile(ms, 0.9), ms.size());
}

void Octomap(const std::filesystem::path& db_dir, double resolution_m) {
  sim::DatabaseOptions options;
  options.only_classes = sim::KitchenFig4ClassNames();
  const sim::ObjectDatabase db = sim::BuildDatabase(sim::kDefaultDatabaseSeed, db_dir, options);
  sim::Renderer renderer(db);
  const sim::Scene scene = sim::KitchenFig4(db);
  const sim::StereoCameraConfig camera;
  const auto viewpoints = sim::MakeViewpoints({});
  scene_model::ServerConfig config;
  if (resolution_m > 0) config.octomap_resolution_m = resolution_m;
  scene_model::SceneModelServer server{config};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> ms;
  std::size_t points_total = 0;
  for (const auto& vp : viewpoints) {
    const sim::RenderedView view = renderer.Render(scene, vp.X_world_camera, camera, vp.id, true);
    // Stereo depth noise: sigma_z = z^2 sigma_d / (f b), 0.25 px disparity noise.
    const double k = 0.25 / (camera.fx * camera.baseline_m);
    std::unordered_set<std::uint64_t> voxels;  // 5 mm voxel filter, first point per voxel
    std::vector<Eigen::Vector3f> cloud;
    for (int v = 0; v < view.depth_m.height; ++v)
      for (int u = 0; u < view.depth_m.width; ++u) {
        const double z0 = view.depth_m.data[static_cast<std::size_t>(v * view.depth_m.width + u)];
        if (z0 <= 0) continue;
        const double z = z0 + k * z0 * z0 * noise(rng);
        const Eigen::Vector3d p_camera((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z);
        const Eigen::Vector3d p = vp.X_world_camera * p_camera;
        const auto key = [&](double x) {
          return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / 0.005)) & 0x1FFFFF);
        };
        if (!voxels.insert(key(p.x()) | key(p.y()) << 21 | key(p.z()) << 42).second) continue;
        cloud.push_back(p.cast<float>());
      }
    points_total += cloud.size();
    const auto t = Clock::now();
    server.InsertCloud(cloud, vp.X_world_camera.translation());
    ms.push_back(Ms(Clock::now() - t));
    std::printf("  viewpoint %u: %zu points (640x480 depth, 5 mm voxel filter), insertion %.1f ms\n", vp.id,
                cloud.size(), ms.back());
  }
  const auto counts = server.map().CountVoxels();
  std::printf("octomap insertion at %.3f m: median %.1f ms per stereo cloud (%zu points on average), 8 views\n",
              server.map().resolution_m(), Median(ms), points_total / viewpoints.size());
  std::printf(
      "octomap after 8 views: memoryUsage() %.2f MiB, %zu leaves, binary message %.1f KiB; workspace voxels "
      "free %zu, occupied %zu, unknown %zu\n",
      server.map().MemoryUsageBytes() / 1048576.0, server.map().LeafCount(), server.map().BinaryData().size() / 1024.0,
      counts.free, counts.occupied, counts.unknown);
}

}  // namespace

int main(int argc, char** argv) {
  int updates = 300;
  bool dds = true, octomap = true;
  std::filesystem::path db_dir = NEXTVIEW_SCENE_MODEL_BENCH_DB;
  std::string snapshot_dir;
  double resolution_m = 0;
  std::string runner = NEXTVIEW_SCENE_MODEL_RUNNER;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--updates" && i + 1 < argc)
      updates = std::atoi(argv[++i]);
    else if (a == "--db" && i + 1 < argc)
      db_dir = argv[++i];
    else if (a == "--snapshot-dir" && i + 1 < argc)
      snapshot_dir = argv[++i];
    else if (a == "--resolution" && i + 1 < argc)
      resolution_m = std::atof(argv[++i]);
    else if (a == "--runner" && i + 1 < argc)
      runner = argv[++i];
    else if (a == "--no-dds")
      dds = false;
    else if (a == "--no-octomap")
      octomap = false;
    else {
      std::fprintf(stderr,
                   "usage: bench_scene_model [--updates N] [--db DIR] [--no-dds] [--no-octomap] "
                   "[--snapshot-dir DIR]\n");
      return 2;
    }
  }
  nextview::log::SetLevel("warn");
  CoreLatency(updates);
  if (dds) {
    const std::string dir = snapshot_dir.empty() ? std::filesystem::temp_directory_path().string() : snapshot_dir;
    DdsLatency(updates, "", false);
    DdsLatency(updates, dir, false);
    DdsLatency(updates, dir, true);
    if (!runner.empty()) DdsLatencyChild(updates, runner);
  }
  if (octomap) Octomap(db_dir, resolution_m);
  return 0;
}
