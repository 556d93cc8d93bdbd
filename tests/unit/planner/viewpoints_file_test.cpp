// The planner over a viewpoints file: scattered viewpoints (no ring), its travel costs in
// place of the angle-and-distance cost, and its unreachable viewpoints never chosen.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/world/world.hpp"
#include "components/planner/poses.hpp"
#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Db;
using testing::MakePlanner;
using testing::Row;

constexpr std::uint32_t kUnreachableId = 105;  // `reachable: false` in the file

const world::ViewpointSet& Scattered() {
  static const world::ViewpointSet set =
      world::ReadViewpointsFile(std::filesystem::path(NEXTVIEW_WORLD_TEST_DATA) / "scattered_12.yaml");
  return set;
}

std::vector<Candidate> CandidatesOf(const world::ViewpointSet& set) {
  std::vector<Candidate> out;
  for (const auto& vp : set.viewpoints) out.push_back({vp.id, vp.X_world_camera, vp.reachable});
  return out;
}

/// A plan input from the file's viewpoint `from_id`, with its travel costs.
PlanInput FromViewpoint(const estimation::Scene& belief, const std::vector<Candidate>& candidates,
                        std::uint32_t from_id) {
  PlanInput input;
  input.belief = &belief;
  input.candidates = candidates;
  input.current_viewpoint_id = from_id;
  input.X_world_camera = Scattered().Find(from_id)->X_world_camera;
  input.travel_cost = &*Scattered().travel_cost;
  return input;
}

TEST(ViewpointsFilePlanning, MoveCostIsTheMatrixEntry) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = CandidatesOf(Scattered());
  const Eigen::MatrixXd& cost = *Scattered().travel_cost;
  Planner planner = MakePlanner();
  for (const std::uint32_t from_id : {101u, 104u, 110u}) {
    const Plan plan = planner.MakePlan(FromViewpoint(belief, candidates, from_id));
    ASSERT_NE(plan.chosen_viewpoint_id, 0u) << plan.reason;
    const auto from = static_cast<Eigen::Index>(*Scattered().IndexOf(from_id));
    const auto chosen = static_cast<Eigen::Index>(*Scattered().IndexOf(plan.chosen_viewpoint_id));
    EXPECT_EQ(Row(plan, plan.chosen_viewpoint_id).cost, cost(from, chosen));
    for (std::size_t j = 0; j < plan.candidates.size(); ++j) {
      if (plan.candidates[j].status != CandidateStatus::kOk) continue;
      EXPECT_EQ(plan.candidates[j].cost, cost(from, static_cast<Eigen::Index>(j))) << plan.candidates[j].viewpoint_id;
    }
  }
}

TEST(ViewpointsFilePlanning, LookaheadPricesItsFirstMoveByTheMatrix) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = CandidatesOf(Scattered());
  PlannerConfig config;
  config.strategy = "lookahead";
  config.lookahead_horizon = 2;
  config.outcome_samples = 1;
  Planner planner = MakePlanner(config);
  const Plan plan = planner.MakePlan(FromViewpoint(belief, candidates, 101));
  ASSERT_NE(plan.chosen_viewpoint_id, 0u) << plan.reason;
  const auto chosen = static_cast<Eigen::Index>(*Scattered().IndexOf(plan.chosen_viewpoint_id));
  EXPECT_EQ(Row(plan, plan.chosen_viewpoint_id).cost, (*Scattered().travel_cost)(0, chosen));
}

TEST(ViewpointsFilePlanning, FromAPoseAtNoViewpointTheCostIsAngleAndDistance) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = CandidatesOf(Scattered());
  PlanInput input = FromViewpoint(belief, candidates, 101);
  input.current_viewpoint_id = 0;
  input.X_world_camera = sim::LookAt({0.0, -0.9, 0.7}, {0.0, 0.0, 0.05});  // none of the file's
  Planner planner = MakePlanner();
  const Plan plan = planner.MakePlan(input);
  ASSERT_NE(plan.chosen_viewpoint_id, 0u) << plan.reason;
  for (std::size_t j = 0; j < plan.candidates.size(); ++j) {
    if (plan.candidates[j].status != CandidateStatus::kOk) continue;
    EXPECT_DOUBLE_EQ(plan.candidates[j].cost,
                     MovementCost(planner.config(), input.X_world_camera, candidates[j].X_world_camera));
  }
}

TEST(ViewpointsFilePlanning, UnreachableViewpointIsReportedAndNeverChosen) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = CandidatesOf(Scattered());
  // Even when moving there is free and it is the only other candidate left.
  Eigen::MatrixXd free_to_it = *Scattered().travel_cost;
  free_to_it.col(*Scattered().IndexOf(kUnreachableId)).setZero();
  for (const char* strategy : {"greedy", "random", "incremental"}) {
    PlannerConfig config;
    config.strategy = strategy;
    Planner planner = MakePlanner(config);
    for (const auto& vp : Scattered().viewpoints) {
      PlanInput input = FromViewpoint(belief, candidates, vp.id);
      input.travel_cost = &free_to_it;
      const Plan plan = planner.MakePlan(input);
      EXPECT_NE(plan.chosen_viewpoint_id, kUnreachableId) << strategy << " from " << vp.id;
      EXPECT_EQ(Row(plan, kUnreachableId).status, CandidateStatus::kUnreachable);
      EXPECT_EQ(Row(plan, kUnreachableId).reason, "not reachable (viewpoints file)");
    }
  }
  PlannerConfig config;
  config.unreachable_viewpoints = {"101", "102", "103", "104", "106", "107", "108", "109", "110", "111"};
  Planner planner = MakePlanner(config);
  const Plan plan = planner.MakePlan(FromViewpoint(belief, candidates, 112));
  EXPECT_EQ(plan.chosen_viewpoint_id, 0u);
  EXPECT_EQ(plan.reason, "no candidate could be evaluated");
}

TEST(ViewpointsFilePlanning, TravelCostOfTheWrongSizeIsRefused) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = CandidatesOf(Scattered());
  const Eigen::MatrixXd small = Eigen::MatrixXd::Zero(3, 3);
  PlanInput input = FromViewpoint(belief, candidates, 101);
  input.travel_cost = &small;
  Planner planner = MakePlanner();
  EXPECT_THROW(planner.MakePlan(input), std::invalid_argument);
}

}  // namespace
}  // namespace nextview::planner
