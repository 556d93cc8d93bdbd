#include "components/planner/lookahead.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "components/planner/poses.hpp"

namespace nextview::planner {

Evaluated EvaluateCandidate(const PlanContext& context, const Belief& belief, std::size_t index,
                            const CameraPlace& from, bool keep_outcomes) {
  const OccupancyMap* occupancy = context.input.occupancy;
  const Candidate& candidate = context.input.candidates[index];
  Evaluated out;
  const bool moves = !SamePose(from.X_world_camera, candidate.X_world_camera);
  const perception::ViewGeometry view = context.predictor.ViewFrom(candidate);
  std::vector<ObjectPrediction> objects;
  if (keep_outcomes) out.outcomes.resize(belief.objects.size());
  for (std::size_t i = 0; i < belief.objects.size(); ++i)
    objects.push_back(
        context.predictor.PredictObject(belief, i, view, moves, occupancy, keep_outcomes ? &out.outcomes[i] : nullptr));
  out.evaluation =
      CandidateRow(context.config, belief, candidate, MoveCost(context, from, index), std::move(objects),
                   UnknownVolumeInView(context.sight, context.unknown, candidate.X_world_camera, occupancy));
  return out;
}

double LookaheadValue(const PlanContext& context, const Belief& belief, std::size_t index, const CameraPlace& from,
                      int horizon, std::mt19937_64& rng, CandidateEvaluation* first) {
  Evaluated evaluated = EvaluateCandidate(context, belief, index, from, horizon > 1);
  double q = evaluated.evaluation.lookahead_value;
  if (horizon > 1) {
    const int samples = context.config.outcome_samples;
    const Candidate& candidate = context.input.candidates[index];
    const CameraPlace there{candidate.viewpoint_id, candidate.X_world_camera, index};
    double future = 0;
    for (int s = 0; s < samples; ++s) {
      const Belief next = context.beliefs.NextBelief(belief, evaluated.outcomes, samples > 1 ? &rng : nullptr);
      future += BestLookaheadValue(context, next, there, horizon - 1, rng);
    }
    q += context.config.discount * future / samples;
  }
  if (first) {
    evaluated.evaluation.lookahead_value = q;
    *first = std::move(evaluated.evaluation);
  }
  return q;
}

double BestLookaheadValue(const PlanContext& context, const Belief& belief, const CameraPlace& from, int horizon,
                          std::mt19937_64& rng) {
  if (horizon <= 0 || belief.all_satisfied) return 0.0;
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < context.input.candidates.size(); ++i) {
    if (!UnavailableReason(context, context.input.candidates[i], from).empty()) continue;
    try {
      best = std::max(best, LookaheadValue(context, belief, i, from, horizon, rng, nullptr));
    } catch (const std::exception&) {
      // A candidate that fails here is simply not an option further down the tree.
    }
  }
  // Not moving on is always possible (worth 0): a later move only adds when it pays.
  return std::isfinite(best) ? std::max(best, 0.0) : 0.0;
}

}  // namespace nextview::planner
