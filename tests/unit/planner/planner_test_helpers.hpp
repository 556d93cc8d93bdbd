#pragma once
// Shared by the planner's unit tests: the small test database, planners over it, and a plan's
// rows looked up by viewpoint and object.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "components/planner/planner.hpp"
#include "planner_test_util.hpp"

namespace nextview::planner::testing {

inline const sim::ObjectDatabase& Db() { return TestDatabase(NEXTVIEW_PLANNER_TEST_DB); }

inline ClassId Id(const char* name) { return Db().Get(name).id; }

inline Planner MakePlanner(PlannerConfig config = {}) {
  return Planner(config, estimation::EstimationConfig{}, perception::MeasurementModel::Default(), Db());
}

inline const CandidateEvaluation& Row(const Plan& plan, std::uint32_t id) {
  for (const auto& c : plan.candidates)
    if (c.viewpoint_id == id) return c;
  throw std::runtime_error("no candidate " + std::to_string(id));
}

inline const ObjectPrediction& ObjectRow(const CandidateEvaluation& e, estimation::InstanceId id) {
  for (const auto& o : e.objects)
    if (o.instance_id == id) return o;
  throw std::runtime_error("no object " + std::to_string(id));
}

inline PlanInput Input(const estimation::Scene& belief, const std::vector<Candidate>& candidates,
                       std::uint32_t from_id) {
  PlanInput input;
  input.belief = &belief;
  input.candidates = candidates;
  input.current_viewpoint_id = from_id;
  input.X_world_camera = candidates.at(from_id - 1).X_world_camera;
  return input;
}

/// A plan from viewpoint 1 with exploration on (`config` otherwise) over `map`, that view not
/// taken (nothing marked as seen through from it).
inline Plan ExplorationPlanFromOne(const estimation::Scene& belief, const std::vector<Candidate>& candidates,
                                   const OccupancyMap& map, PlannerConfig config) {
  config.exploration_weight = 1000.0;
  PlanInput input = Input(belief, candidates, 1);
  input.occupancy = &map;
  input.view_taken_here = false;
  return MakePlanner(config).MakePlan(input);
}

inline void ExpectSameEvaluation(const CandidateEvaluation& a, const CandidateEvaluation& b) {
  EXPECT_EQ(a.viewpoint_id, b.viewpoint_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.expected_entropy, b.expected_entropy);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.lookahead_value, b.lookahead_value);
}

/// One well-known cereal box: satisfied, so only unknown space holds a plan up.
inline estimation::Scene CertainCerealBox() {
  estimation::Scene certain;
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
  return certain;
}

}  // namespace nextview::planner::testing
