#pragma once
/// @file
/// The exploration tour (PlannerConfig::exploration_tour): the cheapest order of views after
/// which no candidate has much unknown space left to reveal, exact over subsets (Held-Karp).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace nextview::planner {

/// The most candidates a tour is planned over: a sample's candidates are a 16-bit mask.
inline constexpr std::size_t kMaxTourCandidates = 16;

/// What a candidate has in sight for the exploration tour: indices of unknown samples in its
/// front (what it is expected to reveal now) and on its open sight lines (front included or
/// not: both count as open).
struct TourSight {
  std::vector<std::uint32_t> front;
  std::vector<std::uint32_t> open;
};
/// How the tour imagines views taken (PlannerConfig exploration_*).
struct TourModel {
  double until_m3{0.0};
  double unrevealed_factor{0.5};
  /// Share of a sample in a taken view's front that the view leaves unknown (0: it reveals
  /// its front whole), per such view.
  double front_left_share{0.0};
  /// One or more: the first move is chosen by its cheapest tours' summed cost over them.
  std::vector<double> deep_shares{0.0};
  /// Charged per m^3 left worth revealing after each view (PlannerConfig::tour_left_cost_per_m3).
  double left_cost_per_m3{0.0};
  /// Per sample, charged per m^3 of it left after each view instead of left_cost_per_m3
  /// (unexplained occupied space is more urgent than unknown space); empty: left_cost_per_m3.
  std::vector<double> sample_left_cost_per_m3;
  /// First moves whose tours cost at most this more than the cheapest are tied, and the one
  /// with the highest first_move_preference goes first (0: the cheapest, as without it).
  double tie_margin{0.0};
  /// Per candidate (empty: none): what it is preferred by among tied first moves.
  std::vector<double> first_move_preference;
};

/// The cheapest tour for exploration (PlannerConfig::exploration_tour): an order of some of
/// n candidates, starting from the camera, after which no candidate has `until_m3` or more
/// left to reveal. A candidate taken reveals the samples in its front (each sample's expected
/// volume in `sample_m3`) and leaves unrevealed_factor of those deeper on its open sight lines;
/// a candidate not taken would reveal its front and deep_share of its deeper samples. Exact
/// over subsets (n <= 16): the cheapest such tour, then the one with fewer views, then the
/// first found; its cost is the movement plus left_cost_per_m3 times the volume left worth
/// revealing after each of its views (0: movement only). With several deep shares: the first
/// move whose cheapest tours cost least summed over them, and its tour for the middle share.
/// First moves within tie_margin of the cheapest are tied: the highest first_move_preference
/// of them goes first.
/// Returns candidate indices in visiting order; empty when nothing is left.
/// @throws std::invalid_argument for sizes that do not match, n outside 1..16, a sample
///   index out of range, no deep share, or a negative or non-finite left cost.
std::vector<std::size_t> CheapestExplorationTour(std::span<const double> cost_from_camera,
                                                 const std::vector<std::vector<double>>& cost_between,
                                                 const std::vector<TourSight>& sight, std::span<const double> sample_m3,
                                                 const TourModel& model);

}  // namespace nextview::planner
