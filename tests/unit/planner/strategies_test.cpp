// The planner's policies: greedy, incremental, random, lookahead, the termination, worker counts and bad
// input.
#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <string>

#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Candidates;
using testing::Db;
using testing::ExpectSameEvaluation;
using testing::Hypothesis;
using testing::Id;
using testing::Input;
using testing::MakePlanner;
using testing::Placed;
using testing::Row;

// --- workers ---------------------------------------------------------------------------------

TEST(PlannerTest, SamePlanWithOneAndTwoWorkers) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  sim::ViewpointConfig rings;
  rings.rings = 2;
  const auto candidates = Candidates(rings);
  for (const char* strategy : {"greedy", "lookahead", "random"}) {
    PlannerConfig one;
    one.strategy = strategy;
    one.outcome_samples = 2;
    PlannerConfig two = one;
    two.workers = 2;
    Planner a = MakePlanner(one);
    Planner b = MakePlanner(two);
    const Plan pa = a.MakePlan(Input(belief, candidates, 6));
    const Plan pb = b.MakePlan(Input(belief, candidates, 6));
    ASSERT_EQ(pa.candidates.size(), pb.candidates.size());
    EXPECT_EQ(pa.chosen_viewpoint_id, pb.chosen_viewpoint_id) << strategy;
    for (std::size_t i = 0; i < pa.candidates.size(); ++i) ExpectSameEvaluation(pa.candidates[i], pb.candidates[i]);
  }
}

// --- policies and termination ----------------------------------------------------------------

TEST(PlannerTest, KitchenFromViewpoint6ChoosesAnotherViewpointWithPositiveValue) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan plan = planner.MakePlan(Input(belief, candidates, 6));
  ASSERT_FALSE(plan.terminate) << plan.reason;
  EXPECT_NE(plan.chosen_viewpoint_id, 6u);
  EXPECT_EQ(Row(plan, 6).status, CandidateStatus::kUnreachable);
  for (const auto& c : plan.candidates) {
    if (c.status != CandidateStatus::kOk) continue;
    EXPECT_NEAR(c.reward, -2.0 * c.expected_entropy - c.cost, 1e-9);
    EXPECT_NEAR(c.value, plan.current_entropy - c.expected_entropy, 1e-9);
    EXPECT_EQ(c.objects.size(), belief.objects.size());
  }
  const auto& best = Row(plan, plan.chosen_viewpoint_id);
  EXPECT_GT(best.value, 0.0);
  for (const auto& c : plan.candidates) {
    if (c.status == CandidateStatus::kOk) {
      EXPECT_LE(c.reward, best.reward);
    }
  }
}

TEST(PlannerTest, IncrementalGoesToTheNextViewpointAroundTheTable) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = Candidates();
  PlannerConfig config;
  config.strategy = "incremental";
  Planner planner = MakePlanner(config);
  EXPECT_EQ(planner.MakePlan(Input(belief, candidates, 6)).chosen_viewpoint_id, 7u);
  EXPECT_EQ(planner.MakePlan(Input(belief, candidates, 8)).chosen_viewpoint_id, 1u);
  config.strategy = "incremental";
  config.incremental_direction = -1;
  config.unreachable_viewpoints = {"5"};
  Planner backwards = MakePlanner(config);
  EXPECT_EQ(backwards.MakePlan(Input(belief, candidates, 6)).chosen_viewpoint_id, 4u);
}

TEST(PlannerTest, RandomIsSeededAndNeverStays) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = Candidates();
  PlannerConfig config;
  config.strategy = "random";
  std::set<std::uint32_t> chosen;
  for (int step = 0; step < 8; ++step) {
    Planner a = MakePlanner(config);
    Planner b = MakePlanner(config);
    PlanInput input = Input(belief, candidates, 6);
    input.step = step;
    const auto ca = a.MakePlan(input).chosen_viewpoint_id;
    EXPECT_EQ(ca, b.MakePlan(input).chosen_viewpoint_id);
    EXPECT_NE(ca, 6u);
    chosen.insert(ca);
  }
  EXPECT_GE(chosen.size(), 3u);
}

TEST(PlannerTest, LookaheadScoresTheFirstMoveWithTheDiscountedFuture) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  const auto candidates = Candidates();
  PlannerConfig config;
  config.strategy = "lookahead";
  config.lookahead_horizon = 2;
  Planner planner = MakePlanner(config);
  const Plan plan = planner.MakePlan(Input(belief, candidates, 6));
  ASSERT_NE(plan.chosen_viewpoint_id, 0u);
  for (const auto& c : plan.candidates) {
    if (c.status != CandidateStatus::kOk) continue;
    const double one_step = 2.0 * c.value - c.cost;
    EXPECT_GE(c.lookahead_value, one_step - 1e-9);  // the future adds a best next move (>= 0 ... or small)
  }
}

TEST(PlannerTest, TerminatesWhenEveryObjectIsSatisfiedOrAtTheStepLimit) {
  estimation::Scene belief;
  belief.objects.push_back(Hypothesis(1, Placed({0, 0, 0.07}, 0.0), {{Id("salt_box"), 1.0}}, 0.001, 0.005));
  const auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan done = planner.MakePlan(Input(belief, candidates, 6));
  EXPECT_TRUE(done.terminate);
  EXPECT_EQ(done.chosen_viewpoint_id, 0u);
  EXPECT_NE(done.reason.find("satisfied"), std::string::npos);

  belief.objects[0] = Hypothesis(1, Placed({0, 0, 0.07}, 0.0), {{Id("salt_box"), 1.0}}, 0.03, 0.3);
  PlannerConfig config;
  config.max_steps = 3;
  Planner limited = MakePlanner(config);
  PlanInput input = Input(belief, candidates, 6);
  input.step = 2;
  EXPECT_FALSE(limited.MakePlan(input).terminate);
  input.step = 3;
  const Plan stop = limited.MakePlan(input);
  EXPECT_TRUE(stop.terminate);
  EXPECT_NE(stop.reason.find("step limit"), std::string::npos);
}

// --- bad input -------------------------------------------------------------------------------

TEST(PlannerTest, EmptySceneGivesTheCheapestMoveAndNoTermination) {
  estimation::Scene empty;
  const auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan plan = planner.MakePlan(Input(empty, candidates, 6));
  EXPECT_FALSE(plan.terminate);
  ASSERT_TRUE(plan.chosen_viewpoint_id == 5u || plan.chosen_viewpoint_id == 7u) << plan.chosen_viewpoint_id;
  for (const auto& c : plan.candidates) {
    if (c.status == CandidateStatus::kOk) {
      EXPECT_EQ(c.value, 0.0);
    }
  }
}

TEST(PlannerTest, ObjectWithNaNIsSkippedAndTheOthersPlanAsWithoutIt) {
  const estimation::Scene clean = testing::KitchenBelief(Db());
  estimation::Scene bad = clean;
  auto broken = bad.objects[3];
  broken.instance_id = 99;
  broken.belief.components[0].gaussian.mean[1] = std::numeric_limits<double>::quiet_NaN();
  bad.objects.insert(bad.objects.begin() + 2, broken);
  const auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan a = planner.MakePlan(Input(clean, candidates, 6));
  const Plan b = planner.MakePlan(Input(bad, candidates, 6));
  ASSERT_EQ(b.skipped_objects.size(), 1u);
  EXPECT_NE(b.skipped_objects[0].find("instance 99"), std::string::npos) << b.skipped_objects[0];
  EXPECT_EQ(a.chosen_viewpoint_id, b.chosen_viewpoint_id);
  for (std::size_t i = 0; i < a.candidates.size(); ++i) ExpectSameEvaluation(a.candidates[i], b.candidates[i]);
}

TEST(PlannerTest, UnreachableOrBrokenCandidatesAreReportedAndDoNotShiftTheOthers) {
  const estimation::Scene belief = testing::KitchenBelief(Db());
  auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan reference = planner.MakePlan(Input(belief, candidates, 6));

  auto with_bad = candidates;
  with_bad[1].X_world_camera.translation().x() = std::numeric_limits<double>::quiet_NaN();  // viewpoint 2
  PlanInput input = Input(belief, with_bad, 6);
  input.unreachable_reason = [](const Candidate& c) {
    return c.viewpoint_id == 4 ? std::string("move failed: blocked") : std::string();
  };
  const Plan plan = planner.MakePlan(input);
  EXPECT_EQ(Row(plan, 2).status, CandidateStatus::kUnreachable);
  EXPECT_NE(Row(plan, 2).reason.find("not finite"), std::string::npos);
  EXPECT_EQ(Row(plan, 4).status, CandidateStatus::kUnreachable);
  EXPECT_EQ(Row(plan, 4).reason, "move failed: blocked");
  for (std::uint32_t id : {1u, 3u, 5u, 7u, 8u}) ExpectSameEvaluation(Row(plan, id), Row(reference, id));
  EXPECT_NE(plan.chosen_viewpoint_id, 2u);
  EXPECT_NE(plan.chosen_viewpoint_id, 4u);

  PlannerConfig config;
  config.unreachable_viewpoints = {"1", "2", "3", "4", "5", "7", "8"};
  Planner stuck = MakePlanner(config);
  const Plan none = stuck.MakePlan(Input(belief, candidates, 6));
  EXPECT_EQ(none.chosen_viewpoint_id, 0u);
  EXPECT_FALSE(none.reason.empty());
}

TEST(PlannerTest, BadConfigIsRejectedNamingTheField) {
  PlannerConfig config;
  config.unreachable_viewpoints = {"three"};
  try {
    MakePlanner(config);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "unreachable_viewpoints[0]");
  }
  config = PlannerConfig{};
  config.exploration_support_step_m = 1e-9;  // would march each column in 10^8 steps
  try {
    MakePlanner(config);
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.field(), "exploration_support_step_m");
    EXPECT_NE(std::string(e.what()).find("1e-09"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nextview::planner
