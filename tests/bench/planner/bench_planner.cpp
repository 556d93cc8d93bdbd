// Planning time of the planner core: kitchen-fig4-like belief (ground-truth
// poses, uncertainty growing with the distance from viewpoint 6, the lower soup box blue or
// green), the full 100-class database, 8 and 64 candidates, 1 and 2 workers in the same run,
// and how the time grows with objects and candidates. Run by hand:
//   build/bench_planner [--reps N] [--quick] [--case STRATEGY CANDIDATES WORKERS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "planner_test_util.hpp"

namespace {

using namespace nextview;
using planner::testing::Candidates;
using planner::testing::KitchenBelief;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

sim::ViewpointConfig RingConfig(int candidates) {
  sim::ViewpointConfig c;
  c.count = std::min(candidates, 16);
  c.rings = std::max(1, candidates / c.count);
  c.ring_height_step_m = 0.15;
  return c;
}

/// Median wall time of MakePlan (ms) over `reps` calls (after one warm-up call).
double TimePlan(planner::Planner& p, const estimation::Scene& belief, const std::vector<planner::Candidate>& candidates,
                int reps, std::uint32_t* chosen = nullptr) {
  planner::PlanInput input;
  input.belief = &belief;
  input.candidates = candidates;
  input.X_world_camera = candidates.at(5).X_world_camera;  // viewpoint 6
  input.current_viewpoint_id = 6;
  const auto first = p.MakePlan(input);
  if (chosen) *chosen = first.chosen_viewpoint_id;
  std::vector<double> ms;
  for (int r = 0; r < reps; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const auto plan = p.MakePlan(input);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  return Median(ms);
}

planner::Planner MakePlanner(const sim::ObjectDatabase& db, int workers, const char* strategy = "greedy") {
  planner::PlannerConfig config;
  config.workers = workers;
  config.strategy = strategy;
  return planner::Planner(config, estimation::EstimationConfig{}, perception::MeasurementModel::Default(), db);
}

struct Options {
  int reps{15};
  bool quick{false};
  /// --case S N W: just that case, timed (for profiling).
  const char* only_strategy{nullptr};
  int only_candidates{0};
  int only_workers{0};
};

/// The options, or nullopt (after the usage) for arguments it does not know.
std::optional<Options> ParseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      o.reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--quick"))
      o.quick = true;
    else if (!std::strcmp(argv[i], "--case") && i + 3 < argc) {
      o.only_strategy = argv[++i];
      o.only_candidates = std::max(1, std::atoi(argv[++i]));
      o.only_workers = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--reps N] [--quick] [--case STRATEGY CANDIDATES WORKERS]\n", argv[0]);
      return std::nullopt;
    }
  }
  if (o.quick) o.reps = 1;
  return o;
}

/// Table II of the kitchen belief from viewpoint 6 over one ring of 8.
void PrintTableII(const sim::ObjectDatabase& db, const estimation::Scene& kitchen) {
  auto p = MakePlanner(db, 1);
  const auto candidates = Candidates(RingConfig(8));
  planner::PlanInput input;
  input.belief = &kitchen;
  input.candidates = candidates;
  input.X_world_camera = candidates.at(5).X_world_camera;
  input.current_viewpoint_id = 6;
  const auto plan = p.MakePlan(input);
  std::printf("\n## Table II for the kitchen-fig4 belief from viewpoint 6 (alpha 2), total entropy %.2f nats\n\n",
              plan.current_entropy);
  std::printf("| viewpoint | cost | expected entropy | value | reward | status |\n|---|---|---|---|---|---|\n");
  for (const auto& c : plan.candidates)
    std::printf("| %u%s | %.2f | %.2f | %.2f | %.2f | %s |\n", c.viewpoint_id,
                c.viewpoint_id == plan.chosen_viewpoint_id ? " (chosen)" : "", c.cost, c.expected_entropy, c.value,
                c.reward, c.status == planner::CandidateStatus::kOk ? "ok" : c.reason.c_str());
}

void BenchGreedyWorkers(const sim::ObjectDatabase& db, const estimation::Scene& kitchen, const Options& o) {
  std::printf("\n## kitchen-fig4 belief (11 objects), greedy, from viewpoint 6\n\n");
  std::printf(
      "| candidates | 1 worker (ms) | 2 workers (ms) | speed-up (median of 21 rounds' ratios) | target | chosen "
      "|\n|---|---|---|---|---|---|\n");
  for (int n : {8, 64}) {
    const auto candidates = Candidates(RingConfig(n));
    auto one = MakePlanner(db, 1);
    auto two = MakePlanner(db, 2);
    std::uint32_t chosen1 = 0, chosen2 = 0;
    // Interleaved rounds, and the speed-up as the median of each round's ratio: load from
    // other processes on this shared machine comes and goes, and hits the two of one round
    // alike more than it hits rounds apart. Each timing spans >= ~50 ms of plans (a 0.5 ms
    // plan timed 15 times would be one scheduler tick).
    const int round_reps =
        o.quick ? o.reps
                : std::clamp(static_cast<int>(50.0 / TimePlan(one, kitchen, candidates, o.reps)), o.reps, 1000);
    std::vector<double> t1, t2, ratios;
    for (int round = 0; round < (o.quick ? 1 : 21); ++round) {
      t1.push_back(TimePlan(one, kitchen, candidates, round_reps, &chosen1));
      t2.push_back(TimePlan(two, kitchen, candidates, round_reps, &chosen2));
      ratios.push_back(t1.back() / t2.back());
    }
    const double m1 = Median(t1), m2 = Median(t2);
    std::printf("| %d | %.2f | %.2f | %.2fx | < %d ms | %u%s |\n", n, m1, m2, Median(ratios), n == 8 ? 100 : 500,
                chosen1, chosen1 == chosen2 ? "" : " (workers disagree!)");
  }
}

void BenchLookaheadWorkers(const sim::ObjectDatabase& db, const estimation::Scene& kitchen, const Options& o) {
  std::printf("\n## lookahead (horizon 2, most likely outcome), kitchen: work enough to share\n\n");
  std::printf("| candidates | 1 worker (ms) | 2 workers (ms) | speed-up |\n|---|---|---|---|\n");
  for (int n : {8, 64}) {
    const auto candidates = Candidates(RingConfig(n));
    auto one = MakePlanner(db, 1, "lookahead");
    auto two = MakePlanner(db, 2, "lookahead");
    const int r = n == 8 ? std::max(1, o.reps / 3) : std::max(1, o.reps / 5);
    std::vector<double> t1, t2, ratios;
    for (int round = 0; round < 5; ++round) {
      t1.push_back(TimePlan(one, kitchen, candidates, r));
      t2.push_back(TimePlan(two, kitchen, candidates, r));
      ratios.push_back(t1.back() / t2.back());
    }
    const double m1 = Median(t1), m2 = Median(t2);
    std::printf("| %d | %.2f | %.2f | %.2fx |\n", n, m1, m2, Median(ratios));
  }
}

void BenchScaling(const sim::ObjectDatabase& db, const Options& o) {
  std::printf("\n## time (ms, 1 worker) vs objects and candidates\n\n");
  const std::vector<int> candidate_counts = o.quick ? std::vector<int>{8, 64} : std::vector<int>{8, 16, 32, 64};
  const std::vector<std::size_t> object_counts =
      o.quick ? std::vector<std::size_t>{1, 11} : std::vector<std::size_t>{1, 3, 6, 11, 22, 33};
  std::printf("| objects \\ candidates |");
  for (int n : candidate_counts) std::printf(" %d |", n);
  std::printf("\n|---|");
  for (std::size_t i = 0; i < candidate_counts.size(); ++i) std::printf("---|");
  std::printf("\n");
  auto one = MakePlanner(db, 1);
  for (std::size_t objects : object_counts) {
    const estimation::Scene belief = KitchenBelief(db, objects);
    std::printf("| %zu |", objects);
    for (int n : candidate_counts) std::printf(" %.2f |", TimePlan(one, belief, Candidates(RingConfig(n)), o.reps));
    std::printf("\n");
  }
}

/// The exploration tour's input for n candidates on a ring: synthetic sight sets like the
/// table's (each candidate sees the samples within 60 degrees of its azimuth, the nearer half
/// of them in front), moves costing 1.4 per ring step.
struct RingTour {
  std::vector<double> sample_m3;
  std::vector<planner::TourSight> sight;
  std::vector<double> from;
  std::vector<std::vector<double>> between;
};

RingTour MakeRingTour(int n, std::size_t samples) {
  RingTour t;
  t.sample_m3.assign(samples, 0.000064);
  t.sight.resize(static_cast<std::size_t>(n));
  t.from.resize(static_cast<std::size_t>(n));
  t.between.assign(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n)));
  const auto azimuth_of = [](std::size_t k) { return std::fmod(static_cast<double>(k) * 2.399963, 2.0 * M_PI); };
  for (int c = 0; c < n; ++c) {
    const double a = 2.0 * M_PI * c / n;
    t.from[static_cast<std::size_t>(c)] = 1.4 * std::min(c + 1, n - c);
    for (int d = 0; d < n; ++d)
      t.between[static_cast<std::size_t>(c)][static_cast<std::size_t>(d)] =
          1.4 * std::min(std::abs(c - d), n - std::abs(c - d));
    for (std::size_t k = 0; k < samples; ++k) {
      const double off = std::abs(std::remainder(azimuth_of(k) - a, 2.0 * M_PI));
      if (off > M_PI / 3) continue;
      (k % 2 ? t.sight[static_cast<std::size_t>(c)].open : t.sight[static_cast<std::size_t>(c)].front)
          .push_back(static_cast<std::uint32_t>(k));
    }
  }
  return t;
}

/// Median time (ms) of CheapestExplorationTour over the ring's input.
double TimeTour(const RingTour& t, const planner::TourModel& model, int reps) {
  std::vector<double> ms;
  for (int r = 0; r < std::max(3, reps / 3); ++r) {
    const auto start = std::chrono::steady_clock::now();
    const auto order = planner::CheapestExplorationTour(t.from, t.between, t.sight, t.sample_m3, model);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (order.empty()) std::printf("(empty tour!) ");
  }
  return Median(ms);
}

// The exploration tour's search (exact over subsets, so it grows as 2^n): 4200 samples (the
// 4 cm grid over the box), one deep share and the hedged three.
void BenchTour(const Options& o) {
  std::printf("\n## exploration tour (CheapestExplorationTour), 4200 samples\n\n");
  std::printf("| candidates | 1 deep share (ms) | hedged, 3 shares (ms) | ratio |\n|---|---|---|---|\n");
  for (int n : o.quick ? std::vector<int>{7} : std::vector<int>{7, 10, 12}) {
    const RingTour tour = MakeRingTour(n, 4200);
    planner::TourModel model;
    model.until_m3 = 0.003;
    model.deep_shares = {0.5};
    const double single = TimeTour(tour, model, o.reps);
    model.deep_shares = {0.0, 0.5, 1.0};
    const double hedged = TimeTour(tour, model, o.reps);
    std::printf("| %d | %.2f | %.2f | %.2fx |\n", n, single, hedged, hedged / single);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Options> options = ParseOptions(argc, argv);
  if (!options) return 2;
  const Options& o = *options;
  const auto db_start = std::chrono::steady_clock::now();
  const sim::ObjectDatabase db = sim::BuildDatabase(sim::kDefaultDatabaseSeed, sim::DefaultDatabaseDir());
  std::printf("database: %zu classes (%.2f s to load/build), hardware threads: %u, reps: %d (median)\n",
              db.classes().size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - db_start).count(),
              std::thread::hardware_concurrency(), o.reps);

  const estimation::Scene kitchen = KitchenBelief(db);
  if (o.only_strategy) {
    auto p = MakePlanner(db, o.only_workers, o.only_strategy);
    std::printf("%s, %d candidates, %d workers: %.3f ms\n", o.only_strategy, o.only_candidates, o.only_workers,
                TimePlan(p, kitchen, Candidates(RingConfig(o.only_candidates)), o.reps));
    return 0;
  }
  PrintTableII(db, kitchen);
  BenchGreedyWorkers(db, kitchen, o);
  BenchLookaheadWorkers(db, kitchen, o);
  BenchScaling(db, o);
  BenchTour(o);
  return 0;
}
