#pragma once
/// @file
/// The look-ahead (Eq. 10, beyond the paper): a candidate's value as the first of several
/// moves, each later one the best from the belief its predicted outcome leaves.

#include <Eigen/Geometry>
#include <cstddef>
#include <random>

#include "components/planner/belief.hpp"
#include "components/planner/evaluation.hpp"
#include "components/planner/plan.hpp"

namespace nextview::planner {

/// One candidate evaluated on a belief: its row of Table II and, when kept, each object's
/// outcomes (what the next belief is made from).
struct Evaluated {
  CandidateEvaluation evaluation;
  BeliefOutcomes outcomes;
};

/// Scores one (already available) candidate, input.candidates[candidate], on `belief` from
/// `from`. @throws on a numerical failure (the caller reports the candidate failed).
[[nodiscard]] Evaluated EvaluateCandidate(const PlanContext& context, const Belief& belief, std::size_t candidate,
                                          const CameraPlace& from, bool keep_outcomes);

/// Eq. 10 in the value form: the discounted value of `horizon` moves from `belief` starting
/// with input.candidates[candidate] (its one-step value, plus the discount times the mean best value of the
/// rest over PlannerConfig::outcome_samples outcomes). `first`, when given, receives the
/// candidate's row with that value as lookahead_value. `rng` draws the sampled outcomes.
/// @throws as EvaluateCandidate.
double LookaheadValue(const PlanContext& context, const Belief& belief, std::size_t candidate, const CameraPlace& from,
                      int horizon, std::mt19937_64& rng, CandidateEvaluation* first);

/// The best LookaheadValue of `horizon` more moves from `belief` and `from` over the available
/// candidates; 0 when none pays (not moving on is always possible), when the horizon is
/// reached or every object is satisfied. Candidates that throw are no option.
double BestLookaheadValue(const PlanContext& context, const Belief& belief, const CameraPlace& from, int horizon,
                          std::mt19937_64& rng);

}  // namespace nextview::planner
