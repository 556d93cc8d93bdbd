#include "components/evaluator/targets.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace nextview::evaluator {
namespace {

// Ten scenes per strategy whose answers are known by construction.
StrategyRuns Runs(double steps, double cost, double recognition, int terminated = 10) {
  StrategyRuns r;
  for (int i = 0; i < 10; ++i) {
    // A spread that is the same for every strategy keeps the paired differences constant.
    r.steps.push_back(steps + i % 3);
    r.movement_cost.push_back(cost + 0.1 * i);
    r.terminated.push_back(i < terminated);
  }
  for (auto& at_step : r.recognition) at_step.assign(10, recognition);
  return r;
}

const TargetCheck& Find(const std::vector<TargetCheck>& checks, const std::string& target) {
  for (const auto& c : checks)
    if (c.target == target) return c;
  throw std::runtime_error("no target '" + target + "'");
}

TEST(Targets, EachIsJudgedOnItsPairedFigures) {
  std::map<std::string, StrategyRuns> runs{
      {"greedy", Runs(2.0, 1.0, 0.9)}, {"incremental", Runs(3.0, 2.0, 0.9)}, {"random", Runs(3.0, 0.5, 0.9, 9)}};
  runs["random"].recognition[2][4] = 1.0;          // random recognises one object more at step 3
  const auto checks = JudgeTargets(runs, 3500.0);  // 58 min 20.0 s
  ASSERT_EQ(checks.size(), 8u);
  // One step fewer in every scene: the exact test's p is 2 / 2^10.
  const auto& fewer = Find(checks, "greedy takes fewer steps than incremental, p < 0.05");
  EXPECT_TRUE(fewer.met);
  EXPECT_EQ(fewer.measured, "2.90 against 3.90: -1.00 (95% interval -1.00 to -1.00), p = 0.00195");
  // The same steps in every scene: no difference, not fewer.
  EXPECT_FALSE(Find(checks, "incremental takes fewer steps than random, p < 0.05").met);
  EXPECT_TRUE(Find(checks, "greedy's movement cost is below incremental's").met);
  EXPECT_FALSE(Find(checks, "greedy's movement cost is below random's").met);
  // Equal recognition meets "at least"; one scene less at one step misses it.
  EXPECT_TRUE(Find(checks, "greedy's recognition rate is at least incremental's at steps 2, 3 and 4").met);
  const auto& recognition = Find(checks, "greedy's recognition rate is at least random's at steps 2, 3 and 4");
  EXPECT_FALSE(recognition.met);
  EXPECT_NE(recognition.measured.find("step 3: 0.900 against 0.910: -0.010"), std::string::npos)
      << recognition.measured;
  const auto& terminated = Find(checks, "greedy terminates in at least 95% of its runs");
  EXPECT_TRUE(terminated.met);
  EXPECT_EQ(terminated.measured, "100.0%");
  const auto& time = Find(checks, "the whole evaluation takes at most 60 minutes");
  EXPECT_TRUE(time.met);
  EXPECT_EQ(time.measured, "58 min 20.0 s");
}

// Fewer on the mean is not enough for the step targets: also more than chance.
TEST(Targets, FewerStepsByChanceAreNotFewer) {
  std::map<std::string, StrategyRuns> runs{{"greedy", Runs(2.0, 1.0, 0.9)}, {"incremental", Runs(2.0, 1.0, 0.9)}};
  runs["incremental"].steps[3] += 1.0;  // one scene one step more: mean -0.1, p = 1
  const auto checks = JudgeTargets(runs, std::nullopt);
  const auto& fewer = Find(checks, "greedy takes fewer steps than incremental, p < 0.05");
  EXPECT_FALSE(fewer.met);
  EXPECT_EQ(fewer.measured.rfind("2.90 against 3.00: -0.10", 0), 0u) << fewer.measured;
  EXPECT_NE(fewer.measured.find("p = 1"), std::string::npos) << fewer.measured;
}

// Recognition is judged at steps 2 to 4 only (step 1 is the same start view for all), and at
// each of them; means equal up to summation order are equal.
TEST(Targets, RecognitionCountsAtStepsTwoToFour) {
  const auto judged = [](int step, double greedy_rate) {
    std::map<std::string, StrategyRuns> runs{{"greedy", Runs(2.0, 1.0, 0.9)}, {"random", Runs(2.0, 1.0, 0.9)}};
    runs["greedy"].recognition[step - 1][0] = greedy_rate;
    return Find(JudgeTargets(runs, std::nullopt), "greedy's recognition rate is at least random's at steps 2, 3 and 4")
        .met;
  };
  EXPECT_TRUE(judged(1, 0.0));
  EXPECT_FALSE(judged(2, 0.8));
  EXPECT_FALSE(judged(4, 0.8));
  EXPECT_TRUE(judged(4, 0.9 - 1e-12));
}

TEST(Targets, TerminationUnderAndTimeOverTheirBarsAreMissed) {
  const std::map<std::string, StrategyRuns> runs{{"greedy", Runs(2.0, 1.0, 0.9, 9)}};
  const auto checks = JudgeTargets(runs, 3600.2);
  ASSERT_EQ(checks.size(), 2u);  // no baseline: nothing to compare
  EXPECT_FALSE(checks[0].met);
  EXPECT_EQ(checks[0].measured, "90.0%");
  EXPECT_FALSE(checks[1].met);
  EXPECT_EQ(checks[1].measured, "60 min 00.2 s");
  // Without the time (runs kept from before) there is no time target.
  EXPECT_EQ(JudgeTargets(runs, std::nullopt).size(), 1u);
  // Without greedy only the ordering of the baselines and the time are judged.
  const std::map<std::string, StrategyRuns> baselines{{"incremental", Runs(2.0, 1.0, 0.9)},
                                                      {"random", Runs(3.0, 2.0, 0.9)}};
  const auto without = JudgeTargets(baselines, 60.0);
  ASSERT_EQ(without.size(), 2u);
  EXPECT_EQ(without[0].target, "incremental takes fewer steps than random, p < 0.05");
  EXPECT_EQ(without[1].target, "the whole evaluation takes at most 60 minutes");
}

TEST(Targets, StrategiesWithDifferentScenesAreRejected) {
  std::map<std::string, StrategyRuns> runs{{"greedy", Runs(2.0, 1.0, 0.9)}, {"random", Runs(3.0, 2.0, 0.9)}};
  runs["random"].steps.pop_back();
  EXPECT_THROW(JudgeTargets(runs, std::nullopt), std::invalid_argument);
}

}  // namespace
}  // namespace nextview::evaluator
