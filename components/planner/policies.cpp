#include "components/planner/policies.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "common/estimation/pose.hpp"
#include "common/sim/rng.hpp"
#include "components/planner/poses.hpp"

namespace nextview::planner {

namespace {

/// incremental: a candidate within this height (m) of the camera stands on its ring (rings
/// are sim::ViewpointConfig::ring_height_step_m apart, far more).
constexpr double kSameRingHeightM = 0.05;
/// incremental: an azimuth step up to this (rad) is the camera's own azimuth, a full turn on.
constexpr double kSameAzimuthRad = 1e-6;
/// incremental: azimuth steps closer than this (rad) are tied (candidate order decides).
constexpr double kAzimuthTieRad = 1e-9;

/// The first row of input.ok with the highest `score` (candidate order breaks ties).
std::size_t FirstBest(const PolicyInput& input, double CandidateEvaluation::*score) {
  std::size_t chosen = input.ok.front();
  for (std::size_t i : input.ok)
    if (input.rows[i].*score > input.rows[chosen].*score) chosen = i;
  return chosen;
}

/// How the tour imagines views taken, from the config, and per sample of `unknown` its
/// volume and what it is charged per m^3 left.
TourModel TourModelFor(const PlannerConfig& config, const UnknownSpace& unknown) {
  TourModel model;
  model.until_m3 = config.explore_until_m3;
  model.unrevealed_factor = config.exploration_unrevealed_factor;
  model.front_left_share = config.tour_front_left_share;
  model.left_cost_per_m3 = config.tour_left_cost_per_m3;
  if (config.tour_unexplained_left_cost_per_m3 > 0.0) {
    model.sample_left_cost_per_m3.resize(unknown.revealable.size());
    for (std::size_t k = 0; k < unknown.revealable.size(); ++k)
      model.sample_left_cost_per_m3[k] =
          unknown.revealable[k].unexplained ? config.tour_unexplained_left_cost_per_m3 : config.tour_left_cost_per_m3;
  }
  const double share = config.tour_deep_share;
  model.deep_shares =
      config.tour_hedge ? std::vector<double>{0.0, share, std::min(1.0, 2.0 * share)} : std::vector<double>{share};
  model.tie_margin = config.tour_tie_margin;
  return model;
}

/// The candidates the tour is planned over: the most revealing first (ties: candidate
/// order), cut to tour_max_candidates, in candidate order.
std::vector<std::size_t> TourCandidates(const PolicyInput& input) {
  std::vector<std::size_t> chosen(input.ok.begin(), input.ok.end());
  std::stable_sort(chosen.begin(), chosen.end(),
                   [&](std::size_t a, std::size_t b) { return input.unknown_m3[a] > input.unknown_m3[b]; });
  chosen.resize(std::min(chosen.size(), static_cast<std::size_t>(input.config.tour_max_candidates)));
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace

std::vector<std::size_t> ExplorationTourOverCandidates(const PolicyInput& input) {
  const PlannerConfig& config = input.config;
  const std::vector<std::size_t> chosen = TourCandidates(input);
  std::vector<double> from(chosen.size());
  std::vector<std::vector<double>> between(chosen.size(), std::vector<double>(chosen.size(), 0.0));
  std::vector<TourSight> sight(chosen.size());
  for (std::size_t a = 0; a < chosen.size(); ++a) {
    const auto& X_a = input.candidates[chosen[a]].X_world_camera;
    from[a] = TravelCost(config, input.travel_cost, input.from_candidate, input.X_world_from, chosen[a], X_a);
    for (std::size_t b = 0; b < chosen.size(); ++b)
      between[a][b] =
          TravelCost(config, input.travel_cost, chosen[a], X_a, chosen[b], input.candidates[chosen[b]].X_world_camera);
    sight[a] = input.in_sight[chosen[a]];
  }
  const UnknownSpace& unknown = input.unknown;
  std::vector<double> sample_m3(unknown.revealable.size());
  for (std::size_t k = 0; k < unknown.revealable.size(); ++k)
    sample_m3[k] = unknown.revealable[k].weight * unknown.cell_m3;
  TourModel model = TourModelFor(config, unknown);
  if (model.tie_margin > 0.0)
    for (std::size_t a = 0; a < chosen.size(); ++a) model.first_move_preference.push_back(input.unknown_m3[chosen[a]]);
  std::vector<std::size_t> order = CheapestExplorationTour(from, between, sight, sample_m3, model);
  for (auto& i : order) i = chosen[i];
  return order;
}

PolicyChoice ChooseGreedy(const PolicyInput& input) {
  PolicyChoice choice;
  if (input.config.exploration_tour && input.only_unknown_space_left) {
    // Only unknown space is left: covering it is a tour, and one-step choices jump across
    // the table to the most revealing view, then back for what lies between.
    choice.tour = ExplorationTourOverCandidates(input);
    if (!choice.tour.empty()) {
      choice.chosen = choice.tour.front();
      return choice;
    }
  }
  choice.chosen = FirstBest(input, &CandidateEvaluation::reward);
  return choice;
}

PolicyChoice ChooseLookahead(const PolicyInput& input) {
  return {FirstBest(input, &CandidateEvaluation::lookahead_value), {}};
}

PolicyChoice ChooseRandom(const PolicyInput& input) {
  std::mt19937_64 rng(sim::CombineSeeds(input.config.seed, static_cast<std::uint64_t>(input.step)));
  std::uniform_int_distribution<std::size_t> pick(0, input.ok.size() - 1);
  return {input.ok[pick(rng)], {}};
}

PolicyChoice ChooseIncremental(const PolicyInput& input) {
  const double from_azimuth = Azimuth(input.X_world_from);
  std::optional<std::size_t> chosen;
  double best_step = std::numeric_limits<double>::infinity();
  bool best_same_ring = false;
  for (std::size_t i : input.ok) {
    const auto& X = input.candidates[i].X_world_camera;
    double step = (Azimuth(X) - from_azimuth) * input.config.incremental_direction;
    while (step <= kSameAzimuthRad) step += estimation::kTwoPi;
    const bool same_ring = std::abs(X.translation().z() - input.X_world_from.translation().z()) < kSameRingHeightM;
    if ((same_ring && !best_same_ring) || (same_ring == best_same_ring && step < best_step - kAzimuthTieRad)) {
      chosen = i;
      best_step = step;
      best_same_ring = same_ring;
    }
  }
  return {chosen, {}};
}

Policy PolicyFor(Strategy strategy) {
  switch (strategy) {
    case Strategy::kGreedy:
      return &ChooseGreedy;
    case Strategy::kRandom:
      return &ChooseRandom;
    case Strategy::kIncremental:
      return &ChooseIncremental;
    case Strategy::kLookahead:
      return &ChooseLookahead;
  }
  return &ChooseGreedy;  // not reached: ParseStrategy gives one of the four
}

}  // namespace nextview::planner
