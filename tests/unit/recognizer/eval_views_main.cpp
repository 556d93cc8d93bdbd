// What the recognizer finds of the evaluation's scenes from every viewpoint, one view at a
// time (the analysis behind docs/eval/HISTORY.md):
//   recognizer_eval_views RUNS_CSV OUT_CSV [TOUR ...]
// RUNS_CSV is an evaluation's runs.csv (its `scene` column, as sim::SceneFromSpec reads it); each scene is
// rendered from the default ring's viewpoints (sim::ViewpointConfig{}, as the evaluation) at
// the commanded poses and recognised; OUT_CSV gets one row per scene, viewpoint and object
// (its position on the table, distance, visible fraction, detected). Printed: the recall of
// objects in plain sight by distance, what the start viewpoint missed, and the share of each
// scene's objects that some view of a fixed tour (e.g. 6,5,4,2,1) or of the random strategy
// (uniform over the other viewpoints each move; its exact expectation) has detected after
// each step. Scenes without objects count as 0.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/sim/rng.hpp"
#include "common/world/world.hpp"
#include "components/recognizer/calibrate.hpp"

namespace {

using namespace nextview;

/// One object as one viewpoint saw it.
struct ObjectInView {
  std::uint32_t viewpoint{0};
  std::size_t instance{0};  ///< 1-based, the scene's order
  std::string class_name;
  Eigen::Vector3d p_world_object{Eigen::Vector3d::Zero()};
  double distance_m{0.0};  ///< object centre to camera
  double visible_fraction{0.0};
  bool detected{false};
};

struct SceneRows {
  int index{0};
  std::string spec;
  std::vector<ObjectInView> rows;  ///< viewpoint by viewpoint
  /// [viewpoint - 1][object]: detected from that viewpoint alone.
  std::vector<std::vector<char>> detected;
};

/// Share of the objects detected by some viewpoint of `views` (1-based ids), 0 without objects.
double Union(const SceneRows& scene, const std::vector<int>& views) {
  const std::size_t n = scene.detected.empty() ? 0 : scene.detected[0].size();
  if (n == 0) return 0.0;
  int found = 0;
  for (std::size_t i = 0; i < n; ++i)
    found += std::any_of(views.begin(), views.end(),
                         [&](int v) { return scene.detected[static_cast<std::size_t>(v - 1)][i] != 0; });
  return static_cast<double>(found) / static_cast<double>(n);
}

/// The random strategy's expected share after `steps` views from `start`: each move uniform
/// over the viewpoints other than the current one.
double RandomExpectation(const SceneRows& scene, int start, int steps, int viewpoints) {
  std::vector<int> path{start};
  std::function<double()> walk = [&]() -> double {
    if (static_cast<int>(path.size()) == steps) return Union(scene, path);
    double sum = 0.0;
    for (int v = 1; v <= viewpoints; ++v) {
      if (v == path.back()) continue;
      path.push_back(v);
      sum += walk();
      path.pop_back();
    }
    return sum / (viewpoints - 1);
  };
  return walk();
}

/// The scene specs of an evaluation's runs.csv, by scene index, each once; nothing (after
/// saying why) when it is not one.
std::optional<std::map<int, std::string>> ReadSceneSpecs(const char* path) {
  std::ifstream runs(path);
  std::string line;
  if (!runs || !std::getline(runs, line) || line.rfind("strategy,scene_index,scene,", 0) != 0) {
    std::fprintf(stderr, "%s: not an evaluation's runs.csv (strategy,scene_index,scene,...)\n", path);
    return std::nullopt;
  }
  std::map<int, std::string> specs;
  for (int row = 2; std::getline(runs, line); ++row) {
    std::stringstream fields(line);
    std::string strategy, index, spec;
    std::getline(fields, strategy, ',');
    std::getline(fields, index, ',');
    std::getline(fields, spec, ',');
    try {
      specs.emplace(std::stoi(index), spec);
    } catch (const std::exception&) {
      std::fprintf(stderr, "%s:%d: no scene index\n", path, row);
      return std::nullopt;
    }
  }
  return specs;
}

/// The tours of the arguments (comma-separated viewpoint ids each); nothing (after saying
/// why) when one is malformed.
std::optional<std::vector<std::vector<int>>> ParseTours(const std::vector<std::string>& arguments) {
  std::vector<std::vector<int>> tours;
  for (const auto& argument : arguments) {
    std::vector<int> tour;
    std::stringstream ids(argument);
    for (std::string id; std::getline(ids, id, ',');) tour.push_back(std::atoi(id.c_str()));
    const int count = sim::ViewpointConfig{}.count;
    if (tour.empty() || std::any_of(tour.begin(), tour.end(), [&](int v) { return v < 1 || v > count; })) {
      std::fprintf(stderr, "tour '%s': viewpoint ids 1-%d, comma-separated\n", argument.c_str(), count);
      return std::nullopt;
    }
    tours.push_back(tour);
  }
  return tours;
}

/// What the evaluation's camera and recognizer are: the same for every scene.
struct Setup {
  const sim::ObjectDatabase& db;
  sim::StereoCameraConfig camera;
  recognizer::RecognizerConfig config;
  sim::ViewpointConfig ring;
  std::vector<sim::Viewpoint> viewpoints;
  recognizer::StereoCalibration calibration;
};

/// Renders `scene_rows`' scene from every viewpoint and recognises it, filling its rows.
/// @return false (after saying why) when its spec is malformed.
bool RecogniseScene(const Setup& setup, sim::Renderer& renderer, recognizer::Recognizer& recognizer,
                    SceneRows& scene_rows) {
  sim::Scene scene;
  try {
    scene = sim::SceneFromSpec(scene_rows.spec, setup.db);  // as the evaluation's camera makes it
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scene %d: %s\n", scene_rows.index, e.what());
    return false;
  }
  // Render noise from the scene's own seed (random:<seed>:...; 0 for a named scene).
  const std::uint64_t seed = scene_rows.spec.rfind("random:", 0) == 0 ? std::stoull(scene_rows.spec.substr(7)) : 0;
  for (const auto& vp : setup.viewpoints) {
    const auto frame = renderer.RenderStereo(scene, vp.X_world_camera, setup.camera,
                                             sim::DeriveSeed(seed, "eval-views:" + std::to_string(vp.id)));
    const auto objects = recognizer.Recognize(recognizer::ToGrey(frame.left.rgb), recognizer::ToGrey(frame.right.rgb),
                                              &frame.left.rgb, setup.calibration, vp.X_world_camera);
    auto& detected = scene_rows.detected.emplace_back();
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& truth = scene.objects[i];
      const auto visibility =
          recognizer::ComputeVisibility(*setup.db.Find(truth.class_id), truth.X_world_object,
                                        static_cast<std::uint32_t>(i + 1), frame.left, setup.config);
      detected.push_back(recognizer::MatchDetection(setup.db, objects, scene.objects, i) >= 0);
      const Eigen::Vector3d p = truth.X_world_object.translation();
      scene_rows.rows.push_back({vp.id, i + 1, truth.class_name, p, (p - vp.X_world_camera.translation()).norm(),
                                 visibility.visible_fraction(), detected.back() != 0});
    }
  }
  return true;
}

/// Every scene recognised on two threads, each with its own renderer and recognizer (neither
/// is thread-safe); rows stay in scene order. @return false when a scene's spec is malformed.
bool RecogniseScenes(const Setup& setup, std::vector<SceneRows>& scenes) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  const auto work = [&] {
    sim::Renderer renderer(setup.db);
    recognizer::Recognizer recognizer(setup.db, perception::MeasurementModel::Default(), setup.config);
    for (std::size_t k = next++; k < scenes.size() && !failed; k = next++) {
      if (!RecogniseScene(setup, renderer, recognizer, scenes[k])) {
        failed = true;
        return;
      }
      std::fprintf(stderr, "scene %d done\n", scenes[k].index);
    }
  };
  std::thread second(work);
  work();
  second.join();
  return !failed;
}

/// Writes every row to `out_path` and prints the recall of objects in plain sight (>= 30% of
/// their facing features visible, as the recognizer's quality bar) by the object centre's
/// distance from the camera, and what the start viewpoint missed, by how much of it was in sight.
void WriteRowsAndPrintRecall(const std::vector<SceneRows>& scenes, const char* out_path, int start_viewpoint) {
  std::ofstream out(out_path);
  out << "scene_index,viewpoint,true_instance,class,x_m,y_m,distance_m,visible_fraction,detected\n";
  std::map<int, std::pair<int, int>> by_distance;  // 5 cm bands: found, in sight
  int start_objects = 0, missed_hidden = 0, missed_partly = 0, missed_in_sight = 0;
  for (const auto& scene : scenes)
    for (const auto& o : scene.rows) {
      out << scene.index << ',' << o.viewpoint << ',' << o.instance << ',' << o.class_name << ','
          << o.p_world_object.x() << ',' << o.p_world_object.y() << ',' << o.distance_m << ',' << o.visible_fraction
          << ',' << o.detected << '\n';
      if (o.visible_fraction >= 0.3) {
        auto& band = by_distance[static_cast<int>(o.distance_m / 0.05)];
        band.first += o.detected;
        ++band.second;
      }
      if (o.viewpoint != static_cast<std::uint32_t>(start_viewpoint)) continue;
      ++start_objects;
      if (o.detected) continue;
      (o.visible_fraction < 0.1 ? missed_hidden : o.visible_fraction < 0.3 ? missed_partly : missed_in_sight)++;
    }
  std::printf("recall of objects in plain sight (>= 30%% visible), by distance:\n");
  for (const auto& [band, counts] : by_distance)
    std::printf("  %.2f-%.2f m: %.3f (%d/%d)\n", band * 0.05, band * 0.05 + 0.05,
                static_cast<double>(counts.first) / counts.second, counts.first, counts.second);
  std::printf(
      "viewpoint %d alone: %d objects, %d missed: %d hidden (< 10%% visible), %d partly (10-30%%), %d in plain "
      "sight\n",
      start_viewpoint, start_objects, missed_hidden + missed_partly + missed_in_sight, missed_hidden, missed_partly,
      missed_in_sight);
}

/// Prints the share of a scene's objects some view so far detected, after steps 1-5, for
/// each tour and for the random strategy (its exact expectation).
void PrintTourShares(const std::vector<SceneRows>& scenes, const std::vector<std::vector<int>>& tours,
                     int start_viewpoint, int viewpoints) {
  std::printf("share of a scene's objects some view so far detected, mean over %zu scenes, after steps 1-5:\n",
              scenes.size());
  const auto print = [&](const std::string& name, const std::function<double(const SceneRows&, int)>& share) {
    std::printf("  %-22s", name.c_str());
    for (int steps = 1; steps <= 5; ++steps) {
      double sum = 0.0;
      for (const auto& s : scenes) sum += share(s, steps);
      std::printf(" %.3f", sum / static_cast<double>(scenes.size()));
    }
    std::printf("\n");
  };
  for (const auto& tour : tours) {
    std::ostringstream name;  // (std::string's operator+ trips GCC 12's -Wrestrict at -O3)
    name << "tour";
    for (int v : tour) name << ' ' << v;
    print(name.str(), [&](const SceneRows& s, int steps) {
      return Union(s, {tour.begin(), tour.begin() + std::min<std::ptrdiff_t>(steps, std::ssize(tour))});
    });
  }
  print("random (expected)",
        [&](const SceneRows& s, int steps) { return RandomExpectation(s, start_viewpoint, steps, viewpoints); });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s RUNS_CSV OUT_CSV [TOUR ...]   (TOUR: viewpoint ids, e.g. 6,5,4,2,1)\n", argv[0]);
    return 2;
  }
  const auto specs = ReadSceneSpecs(argv[1]);
  if (!specs) return 1;
  const auto tours = ParseTours({argv + 3, argv + argc});
  if (!tours) return 2;

  const auto db = sim::BuildDatabase(sim::kDefaultDatabaseSeed, sim::DefaultDatabaseDir());
  const sim::StereoCameraConfig camera;
  const sim::ViewpointConfig ring;
  const Setup setup{db, camera, {}, ring, sim::MakeViewpoints(ring), {camera.Intrinsics(), camera.baseline_m}};
  std::vector<SceneRows> scenes;
  for (const auto& [index, spec] : *specs) scenes.push_back({index, spec, {}, {}});
  if (!RecogniseScenes(setup, scenes)) return 1;

  const int start_viewpoint = static_cast<int>(world::WorldConfig{}.start_viewpoint);
  WriteRowsAndPrintRecall(scenes, argv[2], start_viewpoint);
  PrintTourShares(scenes, *tours, start_viewpoint, static_cast<int>(setup.viewpoints.size()));
}
