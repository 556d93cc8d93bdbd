#include "components/planner/exploration_tour.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace nextview::planner {

namespace {

/// Tour costs closer than this are equal: then the tour of fewer views wins (then the first
/// found), so rounding does not decide between equally dear tours.
constexpr double kCostTieTolerance = 1e-9;
/// First-move preferences must differ by more than this for a tied move to go first.
constexpr double kPreferenceTolerance = 1e-12;
/// CheapestTourFrom's "no previous candidate" (a candidate index is below kMaxTourCandidates).
constexpr std::uint8_t kNoPrevious = 0xff;

bool IsValidCost(double c) { return c >= 0.0 && std::isfinite(c); }

/// Per subset of candidates (bit c): whether after taking them no candidate has until_m3 or
/// more left to reveal, and the unknown volume still worth revealing then (m^3: samples in
/// no taken view's front, each at unrevealed_factor per taken view that saw through it).
/// CheapestExplorationTour's model with one deep share.
struct SubsetsAfterViews {
  std::vector<char> finished;
  /// What the tour is charged per view ending in the subset: the volume left worth revealing,
  /// each sample at its left cost per m^3.
  std::vector<double> left_cost;
};

/// Per sample, the candidates that have it in front / on an open sight line (bit c), and the
/// samples some candidate could reveal.
struct SampleSight {
  std::vector<std::uint16_t> front_of;
  std::vector<std::uint16_t> open_of;
  std::vector<std::size_t> relevant;
};

/// Checks CheapestExplorationTour's input and returns each sample's left cost per m^3.
std::vector<double> CheckedLeftCosts(std::size_t n, const std::vector<std::vector<double>>& cost_between,
                                     const std::vector<TourSight>& sight, std::size_t samples, const TourModel& model) {
  if (n == 0 || n > kMaxTourCandidates || cost_between.size() != n || sight.size() != n || model.deep_shares.empty())
    throw std::invalid_argument(
        "CheapestExplorationTour: needs 1 to 16 candidates with costs and sight for each, and a deep share");
  if (!IsValidCost(model.left_cost_per_m3))
    throw std::invalid_argument("CheapestExplorationTour: left_cost_per_m3 must be finite and not negative");
  std::vector<double> left_cost_per_m3 = model.sample_left_cost_per_m3;
  if (left_cost_per_m3.empty()) left_cost_per_m3.assign(samples, model.left_cost_per_m3);
  if (left_cost_per_m3.size() != samples)
    throw std::invalid_argument("CheapestExplorationTour: sample_left_cost_per_m3 needs one cost per sample");
  if (!std::all_of(left_cost_per_m3.begin(), left_cost_per_m3.end(), IsValidCost))
    throw std::invalid_argument("CheapestExplorationTour: sample_left_cost_per_m3 must be finite and not negative");
  if (!model.first_move_preference.empty() && model.first_move_preference.size() != n)
    throw std::invalid_argument("CheapestExplorationTour: first_move_preference needs one value per candidate");
  if (!IsValidCost(model.tie_margin))
    throw std::invalid_argument("CheapestExplorationTour: tie_margin must be finite and not negative");
  return left_cost_per_m3;
}

SampleSight SightOfSamples(const std::vector<TourSight>& sight, std::size_t samples) {
  SampleSight out{std::vector<std::uint16_t>(samples, 0), std::vector<std::uint16_t>(samples, 0), {}};
  for (std::size_t c = 0; c < sight.size(); ++c) {
    for (std::uint32_t s : sight[c].front) {
      if (s >= samples) throw std::invalid_argument("CheapestExplorationTour: sample index out of range");
      out.front_of[s] |= static_cast<std::uint16_t>(1u << c);
      out.open_of[s] |= static_cast<std::uint16_t>(1u << c);
    }
    for (std::uint32_t s : sight[c].open) {
      if (s >= samples) throw std::invalid_argument("CheapestExplorationTour: sample index out of range");
      out.open_of[s] |= static_cast<std::uint16_t>(1u << c);
    }
  }
  for (std::size_t s = 0; s < samples; ++s)
    if (out.open_of[s]) out.relevant.push_back(s);
  return out;
}

SubsetsAfterViews FinishedSubsets(const SampleSight& sight, std::span<const double> sample_m3,
                                  std::span<const double> left_cost_per_m3, std::size_t n, const TourModel& model,
                                  double deep_share) {
  const std::vector<std::uint16_t>& front_of = sight.front_of;
  const std::vector<std::uint16_t>& open_of = sight.open_of;
  double factor_pow[kMaxTourCandidates + 1], front_left_pow[kMaxTourCandidates + 1];
  factor_pow[0] = front_left_pow[0] = 1.0;
  for (std::size_t k = 1; k <= kMaxTourCandidates; ++k) {
    factor_pow[k] = factor_pow[k - 1] * model.unrevealed_factor;
    front_left_pow[k] = front_left_pow[k - 1] * model.front_left_share;
  }
  const std::size_t subsets = std::size_t{1} << n;
  SubsetsAfterViews out{std::vector<char>(subsets, 0), std::vector<double>(subsets, 0.0)};
  std::vector<double> left_m3(n);
  for (std::size_t visited = 0; visited < subsets; ++visited) {
    std::fill(left_m3.begin(), left_m3.end(), 0.0);
    double left_cost = 0.0;
    for (std::size_t s : sight.relevant) {
      const unsigned front_taken = front_of[s] & visited;
      if (front_taken && model.front_left_share == 0.0) continue;
      const unsigned open_taken = open_of[s] & ~front_of[s] & visited;
      const double m3 =
          sample_m3[s] * front_left_pow[std::popcount(front_taken)] * factor_pow[std::popcount(open_taken)];
      left_cost += left_cost_per_m3[s] * m3;
      for (unsigned others = open_of[s] & ~static_cast<unsigned>(visited); others; others &= others - 1) {
        const int c = std::countr_zero(others);
        left_m3[c] += (front_of[s] >> c & 1) ? m3 : deep_share * m3;
      }
    }
    bool finished = true;
    for (std::size_t c = 0; c < n; ++c)
      if (!(visited >> c & 1) && left_m3[c] >= model.until_m3) finished = false;
    out.finished[visited] = finished;
    out.left_cost[visited] = left_cost;
  }
  return out;
}

/// Held-Karp: the cheapest path from the camera that starts with `first` and ends in a
/// finished subset (ties: fewer views, then the first found); its cost is the movement plus
/// the charge for the volume left after each view (it depends on the subset only, so the
/// search stays exact). @pre !after.finished[0].
std::vector<std::size_t> CheapestTourFrom(std::size_t first, std::span<const double> cost_from_camera,
                                          const std::vector<std::vector<double>>& cost_between,
                                          const SubsetsAfterViews& after, double* tour_cost) {
  const std::vector<char>& done = after.finished;
  const std::size_t n = cost_from_camera.size();
  const std::size_t subsets = std::size_t{1} << n;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  std::vector<double> best(subsets * n, kNone);
  std::vector<std::uint8_t> previous(subsets * n, kNoPrevious);
  best[(std::size_t{1} << first) * n + first] = cost_from_camera[first] + after.left_cost[std::size_t{1} << first];
  double best_cost = kNone;
  int best_views = 0;
  std::size_t best_set = 0, best_last = 0;
  for (std::size_t visited = 1; visited < subsets; ++visited) {
    if (!(visited >> first & 1)) continue;
    const int views = std::popcount(visited);
    for (std::size_t last = 0; last < n; ++last) {
      const double here = best[visited * n + last];
      if (here == kNone) continue;
      if (done[visited]) {
        if (here < best_cost - kCostTieTolerance || (here < best_cost + kCostTieTolerance && views < best_views)) {
          best_cost = here;
          best_views = views;
          best_set = visited;
          best_last = last;
        }
        continue;  // a finished tour goes no further
      }
      for (std::size_t next = 0; next < n; ++next) {
        if (visited >> next & 1) continue;
        const std::size_t to = visited | std::size_t{1} << next;
        const double cost = here + cost_between[last][next] + after.left_cost[to];
        if (cost < best[to * n + next]) {
          best[to * n + next] = cost;
          previous[to * n + next] = static_cast<std::uint8_t>(last);
        }
      }
    }
  }
  std::vector<std::size_t> order;
  for (std::size_t set = best_set, last = best_last; set != 0;) {
    order.push_back(last);
    const std::size_t before = previous[set * n + last];
    set &= ~(std::size_t{1} << last);
    last = before;
  }
  std::reverse(order.begin(), order.end());
  *tour_cost = best_cost;
  return order;
}

/// A first move: its cheapest tours' cost summed over the deep shares, their views, and the
/// tour shown (the middle share's).
struct FirstMove {
  double total;
  std::size_t views;
  std::vector<std::size_t> order;
};

std::vector<FirstMove> FirstMoves(std::span<const double> cost_from_camera,
                                  const std::vector<std::vector<double>>& cost_between,
                                  const std::vector<SubsetsAfterViews>& done, std::size_t shown) {
  const std::size_t n = cost_from_camera.size();
  std::vector<FirstMove> firsts;
  for (std::size_t first = 0; first < n; ++first) {
    double total = 0.0;
    std::size_t views = 0;
    std::vector<std::size_t> order_shown;
    for (std::size_t k = 0; k < done.size(); ++k) {
      double cost = cost_from_camera[first] + done[k].left_cost[std::size_t{1} << first];
      std::vector<std::size_t> order{first};
      if (!done[k].finished[0]) order = CheapestTourFrom(first, cost_from_camera, cost_between, done[k], &cost);
      total += cost;
      views += order.size();
      if (k == shown) order_shown = std::move(order);
    }
    firsts.push_back({total, views, std::move(order_shown)});
  }
  return firsts;
}

/// The first move whose tours cost least (ties: fewer views, then the first), or among those
/// within tie_margin of it the one of the highest first_move_preference.
std::size_t BestFirstMove(const std::vector<FirstMove>& firsts, const TourModel& model) {
  std::size_t best = 0;
  for (std::size_t f = 1; f < firsts.size(); ++f)
    if (firsts[f].total < firsts[best].total - kCostTieTolerance ||
        (firsts[f].total < firsts[best].total + kCostTieTolerance && firsts[f].views < firsts[best].views))
      best = f;
  if (model.tie_margin > 0.0 && !model.first_move_preference.empty()) {
    const double cheapest = firsts[best].total;
    for (std::size_t f = 0; f < firsts.size(); ++f)
      if (firsts[f].total <= cheapest + model.tie_margin + kCostTieTolerance &&
          model.first_move_preference[f] > model.first_move_preference[best] + kPreferenceTolerance)
        best = f;
  }
  return best;
}

}  // namespace

std::vector<std::size_t> CheapestExplorationTour(std::span<const double> cost_from_camera,
                                                 const std::vector<std::vector<double>>& cost_between,
                                                 const std::vector<TourSight>& sight, std::span<const double> sample_m3,
                                                 const TourModel& model) {
  const std::size_t n = cost_from_camera.size();
  const std::vector<double> left_cost_per_m3 = CheckedLeftCosts(n, cost_between, sight, sample_m3.size(), model);
  const SampleSight samples = SightOfSamples(sight, sample_m3.size());
  // After the candidates in `visited` are taken, a sample one of them had in front is
  // revealed; one on their open sight lines only keeps unrevealed_factor per such view. What
  // a candidate outside `visited` would then still reveal: its front samples, and deep_share
  // of the ones deeper on its open sight lines (they come to the front as the space before
  // them is revealed). The tour may end where that is under until_m3 for every candidate.
  std::vector<SubsetsAfterViews> done;
  bool anything_left = false;
  for (double share : model.deep_shares) {
    done.push_back(FinishedSubsets(samples, sample_m3, left_cost_per_m3, n, model, share));
    anything_left = anything_left || !done.back().finished[0];
  }
  if (!anything_left) return {};
  // The first move whose cheapest tours cost least summed over the deep shares (a share by
  // which nothing is left costs just that move, and what is left after it).
  const std::vector<FirstMove> firsts = FirstMoves(cost_from_camera, cost_between, done, model.deep_shares.size() / 2);
  return firsts[BestFirstMove(firsts, model)].order;
}

}  // namespace nextview::planner
