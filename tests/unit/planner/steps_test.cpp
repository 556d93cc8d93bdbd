// The planner's steps called alone, as MakePlan calls them: pose comparison, the unknown space
// of a plan and what a view has of it, and the policies on given rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "components/planner/belief.hpp"
#include "components/planner/policies.hpp"
#include "components/planner/poses.hpp"
#include "components/planner/unknown_space.hpp"
#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Candidates;
using testing::CertainCerealBox;
using testing::Db;
using testing::Input;
using testing::MakePlanner;
using testing::Placed;
using testing::Row;

TEST(PlanStepsTest, SamePoseMeansWithinOneCentimetreAndOneHundredthOfARadian) {
  const Eigen::Isometry3d X_world_a = Placed({0.5, 0.2, 0.3}, 0.4);
  const auto shifted = [&](double dx_m) {
    Eigen::Isometry3d X = X_world_a;
    X.translation().x() += dx_m;
    return X;
  };
  const auto turned = [&](double angle_rad) {
    return Eigen::Isometry3d(X_world_a * Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY()));
  };
  EXPECT_TRUE(SamePose(X_world_a, shifted(0.9 * kSamePlaceDistanceM)));
  EXPECT_FALSE(SamePose(X_world_a, shifted(1.1 * kSamePlaceDistanceM)));
  EXPECT_TRUE(SamePose(X_world_a, turned(0.9 * kSamePlaceAngleRad)));
  EXPECT_FALSE(SamePose(X_world_a, turned(1.1 * kSamePlaceAngleRad)));
}

// What PrepareUnknownSpace returns is what the plan's rows are made from: each candidate's
// unknown volume in view is UnknownVolumeInView of it, a query that can be repeated.
TEST(PlanStepsTest, UnknownSpacePreparedAloneGivesThePlanRowsVolumes) {
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  const estimation::EstimationConfig estimation;
  const estimation::Scene scene = CertainCerealBox();
  const Belief belief = BeliefModel(config, estimation, Db()).MakeBelief(scene, nullptr);
  const sim::CameraIntrinsics intrinsics = config.camera.Intrinsics();
  const SightModel sight{config, intrinsics};
  const PointOccupancyMap map(
      {}, [](const Eigen::Vector3d& p) { return p.y() < -0.2; }, 0.01);
  const auto candidates = Candidates();
  PlanInput input = Input(scene, candidates, 1);
  input.occupancy = &map;
  input.view_taken_here = false;

  const UnknownSpace unknown = PrepareUnknownSpace(sight, belief, input);
  EXPECT_GT(unknown.unknown_samples, 0u);
  EXPECT_FALSE(unknown.revealable.empty());
  EXPECT_TRUE(unknown.taken_views.empty());
  const Plan plan = MakePlanner(config).MakePlan(input);
  EXPECT_EQ(plan.unknown_workspace_m3, unknown.UnknownWorkspaceVolume());
  for (const Candidate& c : candidates) {
    if (Row(plan, c.viewpoint_id).status != CandidateStatus::kOk) continue;
    const double once = UnknownVolumeInView(sight, unknown, c.X_world_camera, &map);
    EXPECT_EQ(once, Row(plan, c.viewpoint_id).unknown_volume_m3) << c.viewpoint_id;
    EXPECT_EQ(UnknownVolumeInView(sight, unknown, c.X_world_camera, &map), once) << c.viewpoint_id;
  }

  // The view just taken is marked with what it saw through: nothing more to reveal there.
  input.view_taken_here = true;
  const UnknownSpace after = PrepareUnknownSpace(sight, belief, input);
  ASSERT_EQ(after.taken_views.size(), 1u);
  EXPECT_EQ(UnknownVolumeInView(sight, after, candidates[0].X_world_camera, &map), 0.0);

  // No map, or exploration off: nothing.
  input.occupancy = nullptr;
  EXPECT_TRUE(PrepareUnknownSpace(sight, belief, input).taken_views.empty());
  EXPECT_EQ(PrepareUnknownSpace(sight, belief, input).unknown_samples, 0u);
  const PlannerConfig off;
  const SightModel paper_sight{off, intrinsics};
  input.occupancy = &map;
  EXPECT_TRUE(PrepareUnknownSpace(paper_sight, belief, input).revealable.empty());
}

// The policies choose among the given rows alone: greedy the first best reward, lookahead
// the first best look-ahead value, incremental the next evaluated viewpoint around the ring,
// random a seeded one of them.
TEST(PlanStepsTest, PoliciesChooseAmongTheEvaluatedRows) {
  const auto candidates = Candidates();  // viewpoints 1..8 counter-clockwise on one ring
  std::vector<CandidateEvaluation> rows(candidates.size());
  const std::vector<double> rewards{1.0, 3.0, 3.0, 2.0, 0.5, 2.5, 9.0, 9.0};
  const std::vector<double> lookahead{0.0, 1.0, 2.0, 9.0, 3.0, 4.0, 9.0, 9.0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].viewpoint_id = candidates[i].viewpoint_id;
    rows[i].reward = rewards[i];
    rows[i].lookahead_value = lookahead[i];
  }
  const std::vector<std::size_t> ok{0, 1, 2, 4, 5};  // viewpoints 4, 7 and 8 not evaluated
  const UnknownSpace unknown;
  PlannerConfig config;
  PolicyInput input{.config = config,
                    .candidates = candidates,
                    .rows = rows,
                    .ok = ok,
                    .X_world_from = candidates[0].X_world_camera,
                    .unknown = unknown};

  EXPECT_EQ(ChooseGreedy(input).chosen, 1u);  // tied with 2: candidate order
  EXPECT_TRUE(ChooseGreedy(input).tour.empty());
  EXPECT_EQ(ChooseLookahead(input).chosen, 5u);
  EXPECT_EQ(ChooseIncremental(input).chosen, 1u);
  config.incremental_direction = -1;
  EXPECT_EQ(ChooseIncremental(input).chosen, 5u);
  const auto random = ChooseRandom(input).chosen;
  ASSERT_TRUE(random.has_value());
  EXPECT_NE(std::find(ok.begin(), ok.end(), *random), ok.end());
  EXPECT_EQ(ChooseRandom(input).chosen, random);
  EXPECT_EQ(PolicyFor(Strategy::kGreedy), &ChooseGreedy);
  EXPECT_EQ(PolicyFor(Strategy::kRandom), &ChooseRandom);
  EXPECT_EQ(PolicyFor(Strategy::kIncremental), &ChooseIncremental);
  EXPECT_EQ(PolicyFor(Strategy::kLookahead), &ChooseLookahead);
}

}  // namespace
}  // namespace nextview::planner
