// Benchmark of the estimation core: one full scene update (association
// included) of N objects with K components each by a 12-detection measurement, the way
// the server runs it per measurement and the planner per "what if" (on a copy).
//
// Run: build/bench_estimation [--benchmark_filter=...]. Prints Google Benchmark's
// table (median over repetitions) and then a growth table objects x components.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "common/estimation/scene.hpp"

namespace nextview::estimation {
namespace {

constexpr int kDetections = 12;
constexpr double kSpacingM = 0.15;  // grid pitch on the table

std::vector<ObjectShape> Shapes() {
  std::vector<ObjectShape> shapes;
  for (int c = 0; c < 8; ++c) {
    if (c % 2 == 0) {
      shapes.push_back(ObjectShape::Box(Eigen::Vector3d(0.03 + 0.002 * c, 0.02, 0.04)));
    } else {
      shapes.push_back(ObjectShape::Cylinder(0.03, 0.08));
    }
  }
  return shapes;
}

Matrix6d Covariance(double sigma_t, double sigma_r) {
  Vector6d d;
  d << sigma_t * sigma_t, sigma_t * sigma_t, sigma_t * sigma_t, sigma_r * sigma_r, sigma_r * sigma_r, sigma_r * sigma_r;
  return d.asDiagonal();
}

Vector6d GridPose(int index, int columns) {
  Vector6d pose;
  pose << kSpacingM * (index % columns), kSpacingM * (index / columns), 0.04, 0.0, 0.0, 0.1 * (index % 30);
  return pose;
}

struct Setup {
  Scene scene;
  std::vector<Detection> detections;
};

// N objects on a grid, K components each (spread around the object's pose); 12 detections:
// up to 10 of existing objects, the rest of objects not yet in the scene.
Setup MakeSetup(int objects, int components, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int columns = 10;
  Setup s;
  for (int i = 0; i < objects; ++i) {
    ObjectHypothesis h;
    h.instance_id = s.scene.next_instance_id++;
    h.observations = 1;
    for (int k = 0; k < components; ++k) {
      Gaussian6 g;
      g.mean = GridPose(i, columns);
      for (int d = 0; d < 6; ++d) g.mean(d) += (d < 3 ? 0.005 : 0.03) * normal(rng);
      g.covariance = Covariance(0.01, 0.08);
      h.belief.components.push_back({1.0 / components, g, static_cast<ClassId>(i % 8)});
    }
    s.scene.objects.push_back(h);
  }
  const int existing = std::min(objects, 10);
  for (int j = 0; j < kDetections; ++j) {
    const int index = j < existing ? j * objects / existing : objects + j;  // new ones beyond the last
    Gaussian6 z;
    z.mean = GridPose(index, columns);
    for (int d = 0; d < 6; ++d) z.mean(d) += (d < 3 ? 0.004 : 0.03) * normal(rng);
    z.covariance = Covariance(0.006, 0.05);
    Detection det;
    det.likelihood.components.push_back({1.0, z, static_cast<ClassId>(index % 8)});
    s.detections.push_back(det);
  }
  return s;
}

void BM_SceneUpdate(benchmark::State& state) {
  const int objects = static_cast<int>(state.range(0));
  const int components = static_cast<int>(state.range(1));
  const bool outlier_modes = state.range(2) != 0;
  const std::vector<ObjectShape> shapes = Shapes();
  const ShapeLookup lookup = [&shapes](ClassId id) { return id < shapes.size() ? &shapes[id] : nullptr; };
  EstimationConfig config;  // defaults: K = 5, geometric check with 32 samples, outlier modes on
  if (!outlier_modes) config.pose_outlier_probability = 0.0;  // Eq. 7 alone: the baseline
  const Setup setup = MakeSetup(objects, components, 7);
  std::mt19937_64 rng(11);
  std::size_t new_instances = 0;
  Scene scene;
  for (auto _ : state) {
    // A fresh copy of the prior scene per iteration, outside the timing (the server updates
    // in place; a planner "what if" adds this copy). Assigning into the same Scene reuses
    // its storage, so allocator effects do not swamp the update being measured.
    state.PauseTiming();
    scene = setup.scene;
    state.ResumeTiming();
    const SceneUpdateReport report = UpdateScene(scene, setup.detections, lookup, config, rng);
    benchmark::DoNotOptimize(scene.objects.data());
    new_instances = scene.objects.size() - setup.scene.objects.size();
    benchmark::DoNotOptimize(report.associations.data());
  }
  state.counters["objects"] = objects;
  state.counters["components"] = components;
  state.counters["outlier_modes"] = outlier_modes;
  state.counters["new_instances"] = static_cast<double>(new_instances);
}

// The headline case first, with and without the outlier modes (what they cost), then the
// growth grid.
BENCHMARK(BM_SceneUpdate)
    ->Args({10, 5, 1})
    ->Args({10, 5, 0})
    ->ArgsProduct({{10, 20, 50, 100}, {1, 2, 4, 5, 8}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(7)
    ->ReportAggregatesOnly(true);

// Collects the medians for the growth table while printing as usual.
class TableReporter : public benchmark::ConsoleReporter {
 public:
  TableReporter() : ConsoleReporter(OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      const int objects = static_cast<int>(run.counters.at("objects").value);
      const int components = static_cast<int>(run.counters.at("components").value);
      if (run.counters.at("outlier_modes").value == 0.0) {
        eq7_only_ms_ = run.GetAdjustedRealTime();
        continue;
      }
      median_ms_[{objects, components}] = run.GetAdjustedRealTime();  // in the run's unit (ms)
    }
  }

  void PrintTable() const {
    std::printf(
        "\nMedian full-update time [ms], %d detections, association included (rows: objects, columns: components)\n",
        kDetections);
    std::printf("%8s", "objects");
    for (int k : {1, 2, 4, 5, 8}) std::printf("%10d", k);
    std::printf("\n");
    for (int n : {10, 20, 50, 100}) {
      std::printf("%8d", n);
      for (int k : {1, 2, 4, 5, 8}) {
        const auto it = median_ms_.find({n, k});
        if (it == median_ms_.end()) {
          std::printf("%10s", "-");
        } else {
          std::printf("%10.3f", it->second);
        }
      }
      std::printf("\n");
    }
    const auto headline = median_ms_.find({10, 5});
    if (eq7_only_ms_ > 0.0 && headline != median_ms_.end())
      std::printf("\n10 objects x 5 components: %.3f ms with the outlier modes, %.3f ms with Eq. 7 alone (%.2fx)\n",
                  headline->second, eq7_only_ms_, headline->second / eq7_only_ms_);
  }

 private:
  std::map<std::pair<int, int>, double> median_ms_;
  double eq7_only_ms_{0.0};
};

}  // namespace
}  // namespace nextview::estimation

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  nextview::estimation::TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintTable();
  benchmark::Shutdown();
  return 0;
}
