#include "components/planner/evaluation.hpp"

#include <algorithm>
#include <cstddef>
#include <exception>
#include <random>

#include "common/sim/rng.hpp"
#include "components/planner/lookahead.hpp"
#include "components/planner/poses.hpp"

namespace nextview::planner {

namespace {

/// A row per candidate: its viewpoint id, and kUnreachable with the reason where `unavailable`
/// gives one (the others kOk, to be evaluated).
std::vector<CandidateEvaluation> UnevaluatedRows(const PlanInput& input, const std::vector<std::string>& unavailable) {
  std::vector<CandidateEvaluation> rows(input.candidates.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].viewpoint_id = input.candidates[i].viewpoint_id;
    if (!unavailable[i].empty()) {
      rows[i].status = CandidateStatus::kUnreachable;
      rows[i].reason = unavailable[i];
    }
  }
  return rows;
}

CandidateEvaluation FailedRow(const Candidate& candidate, const std::string& reason) {
  CandidateEvaluation row;
  row.viewpoint_id = candidate.viewpoint_id;
  row.status = CandidateStatus::kFailed;
  row.reason = reason;
  return row;
}

/// The one-step predictions, item (candidate i, object j) at i * per_candidate + j, and each
/// candidate's unknown space in view at j = per_candidate - 1; an item's error (empty: none).
struct OneStepPredictions {
  std::size_t per_candidate{0};
  std::vector<ObjectPrediction> predictions;
  std::vector<double> unknown_m3;
  std::vector<TourSight> in_sight;
  std::vector<std::string> errors;
};

// One work item per (candidate, object), and one per candidate for the unknown space in
// view: a few candidates of many objects still share out evenly (by candidate alone, 7
// candidates split 4 / 3 between two workers).
OneStepPredictions PredictOneStep(const PlanContext& context, WorkerPool& pool, const Belief& belief,
                                  const CameraPlace& from, const std::vector<std::string>& unavailable) {
  const PlanInput& input = context.input;
  const std::size_t n = input.candidates.size();
  const std::size_t m = belief.objects.size() + 1;
  OneStepPredictions out;
  out.per_candidate = m;
  out.predictions.resize(n * m);
  out.unknown_m3.assign(n, 0.0);
  out.in_sight.assign(n, {});
  out.errors.resize(n * m);
  pool.ParallelFor(n * m, [&](std::size_t item) {
    const std::size_t i = item / m, j = item % m;
    if (!unavailable[i].empty()) return;
    const Candidate& candidate = input.candidates[i];
    try {
      if (j + 1 == m) {
        out.unknown_m3[i] =
            UnknownVolumeInView(context.sight, context.unknown, candidate.X_world_camera, input.occupancy,
                                context.config.exploration_tour ? &out.in_sight[i] : nullptr);
      } else {
        const bool moves = !SamePose(from.X_world_camera, candidate.X_world_camera);
        out.predictions[item] = context.predictor.PredictObject(belief, j, context.predictor.ViewFrom(candidate), moves,
                                                                input.occupancy, nullptr);
      }
    } catch (const std::exception& e) {
      out.errors[item] = e.what();
    }
  });
  return out;
}

}  // namespace

CameraPlace WhereTheCameraStands(const PlanInput& input) {
  CameraPlace place;
  place.viewpoint_id = input.current_viewpoint_id;
  place.X_world_camera = IsFinite(input.X_world_camera) ? input.X_world_camera : Eigen::Isometry3d::Identity();
  if (place.viewpoint_id == 0) {
    for (const auto& c : input.candidates)
      if (IsFinite(c.X_world_camera) && SamePose(c.X_world_camera, place.X_world_camera))
        place.viewpoint_id = c.viewpoint_id;
  }
  if (place.viewpoint_id != 0) {
    for (std::size_t i = 0; i < input.candidates.size() && !place.candidate_index; ++i)
      if (input.candidates[i].viewpoint_id == place.viewpoint_id) place.candidate_index = i;
  }
  return place;
}

double MoveCost(const PlanContext& context, const CameraPlace& from, std::size_t to) {
  const PlanInput& input = context.input;
  return TravelCost(context.config, input.travel_cost, from.candidate_index, from.X_world_camera, to,
                    input.candidates[to].X_world_camera);
}

std::string UnavailableReason(const PlanContext& context, const Candidate& candidate, const CameraPlace& from) {
  if (!IsFinite(candidate.X_world_camera)) return "candidate pose is not finite";
  const auto& unreachable = context.unreachable_ids;
  if (std::find(unreachable.begin(), unreachable.end(), candidate.viewpoint_id) != unreachable.end())
    return "listed in planner.unreachable_viewpoints";
  if (!candidate.reachable) return "not reachable (viewpoints file)";
  if (context.input.unreachable_reason)
    if (std::string why = context.input.unreachable_reason(candidate); !why.empty()) return why;
  const bool here = (from.viewpoint_id != 0 && candidate.viewpoint_id == from.viewpoint_id) ||
                    (from.viewpoint_id == 0 && SamePose(candidate.X_world_camera, from.X_world_camera));
  if (here && !context.config.allow_stay) return "the current viewpoint (planner.allow_stay is false)";
  return {};
}

CandidateEvaluations EvaluateOneStep(const PlanContext& context, WorkerPool& pool, const Belief& belief,
                                     const CameraPlace& from, const std::vector<std::string>& unavailable) {
  const PlanInput& input = context.input;
  OneStepPredictions predicted = PredictOneStep(context, pool, belief, from, unavailable);
  const std::size_t m = predicted.per_candidate;
  const auto at = [m](auto& items, std::size_t i, std::size_t j) {
    return items.begin() + static_cast<std::ptrdiff_t>(i * m + j);
  };
  CandidateEvaluations out;
  out.rows = UnevaluatedRows(input, unavailable);
  // Rows are summed in object order, so the plan is the same for any worker count.
  for (std::size_t i = 0; i < out.rows.size(); ++i) {
    if (!unavailable[i].empty()) continue;
    const auto first_error = std::find_if(at(predicted.errors, i, 0), at(predicted.errors, i, m),
                                          [](const std::string& e) { return !e.empty(); });
    if (first_error != at(predicted.errors, i, m)) {
      out.rows[i] = FailedRow(input.candidates[i], *first_error);
      continue;
    }
    std::vector<ObjectPrediction> objects(at(predicted.predictions, i, 0), at(predicted.predictions, i, m - 1));
    out.rows[i] = CandidateRow(context.config, belief, input.candidates[i], MoveCost(context, from, i),
                               std::move(objects), predicted.unknown_m3[i]);
    out.rows[i].status = CandidateStatus::kOk;
  }
  out.unknown_m3 = std::move(predicted.unknown_m3);
  out.in_sight = std::move(predicted.in_sight);
  return out;
}

CandidateEvaluations EvaluateByLookahead(const PlanContext& context, WorkerPool& pool, const Belief& belief,
                                         const CameraPlace& from, const std::vector<std::string>& unavailable) {
  const PlanInput& input = context.input;
  CandidateEvaluations out;
  out.rows = UnevaluatedRows(input, unavailable);
  // A look-ahead tree per candidate: work enough to share by candidates.
  pool.ParallelFor(out.rows.size(), [&](std::size_t i) {
    if (!unavailable[i].empty()) return;
    const Candidate& candidate = input.candidates[i];
    try {
      std::mt19937_64 rng(sim::CombineSeeds(
          sim::CombineSeeds(context.config.seed, static_cast<std::uint64_t>(input.step)), candidate.viewpoint_id));
      LookaheadValue(context, belief, i, from, context.config.lookahead_horizon, rng, &out.rows[i]);
      out.rows[i].status = CandidateStatus::kOk;
    } catch (const std::exception& e) {
      out.rows[i] = FailedRow(candidate, e.what());
    }
  });
  return out;
}

}  // namespace nextview::planner
