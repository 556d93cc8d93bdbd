// The exploration tour (PlannerConfig::exploration_tour): CheapestExplorationTour alone, and greedy going to its first
// view.
#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Candidates;
using testing::CertainCerealBox;
using testing::ExpectSameEvaluation;
using testing::Hypothesis;
using testing::Id;
using testing::Input;
using testing::MakePlanner;
using testing::Placed;

// --- exploration tour --------------------------------------------------------------------------

// Candidates 0..3 on a line, one metre apart, the camera one metre before candidate 0: the
// cost of a move is the distance.
struct LineOfCandidates {
  std::vector<double> from{1.0, 2.0, 3.0, 4.0};
  std::vector<std::vector<double>> between{{0, 1, 2, 3}, {1, 0, 1, 2}, {2, 1, 0, 1}, {3, 2, 1, 0}};
  std::vector<TourSight> sight = std::vector<TourSight>(4);
};

// A view that leaves some of its front unknown (tour_front_left_share): a second view of the
// same space is needed once what the first leaves is worth revealing.
TEST(ExplorationTourTest, AViewThatLeavesPartOfItsFrontNeedsASecondOne) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002};
  line.sight[0].front = {0};
  line.sight[1].front = {0};
  TourModel model;
  model.until_m3 = 0.001;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0}));
  model.front_left_share = 0.4;  // 0.8 l left for candidate 1: under the limit
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0}));
  model.front_left_share = 0.6;  // 1.2 l left
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 1}));
}

TEST(ExplorationTourTest, IsTheCheapestOrderAfterWhichNoCandidateHasMuchLeft) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002, 0.002, 0.002};
  TourModel model;
  model.until_m3 = 0.001;
  // Sample 0 in front of candidate 0 only, sample 1 of candidate 3 only: both must be taken,
  // near first (1 + 3 beats 4 + 3).
  line.sight[0].front = {0};
  line.sight[3].front = {1};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  // Sample 1 in front of candidate 1 too: the nearer one covers it (1 + 1 beats 1 + 3).
  line.sight[1].front = {1};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 1}));
  // One view more rather than a dearer pair: sample 2 in front of candidate 2, and candidate 1
  // no longer sees sample 1 but candidate 2 does (0, 2: 1 + 2 beats nothing cheaper).
  line.sight[1].front.clear();
  line.sight[2].front = {1, 2};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 2}));
  // Under the threshold everywhere: nothing to tour.
  model.until_m3 = 0.0045;
  EXPECT_TRUE(CheapestExplorationTour(line.from, line.between, line.sight, m3, model).empty());
}

TEST(ExplorationTourTest, ViewsThatSeeThroughLeaveAShareAndDeepSpaceCountsItsShare) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002};
  TourModel model;
  model.until_m3 = 0.0015;
  // Sample 0 in front of candidate 3, deep on candidate 0's open sight line.
  line.sight[3].front = {0};
  line.sight[0].open = {0};
  // Candidate 0 leaves half of it (0.001 < 0.0015): the cheap view is enough.
  model.unrevealed_factor = 0.5;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0}));
  // Leaving all of it, only candidate 3 reveals it (going there directly is cheapest).
  model.unrevealed_factor = 1.0;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{3}));
  // A sample deep on candidate 1's sight line only: nothing left, unless deep space counts.
  line.sight[3].front.clear();
  line.sight[0].open.clear();
  line.sight[1].open = {0};
  EXPECT_TRUE(CheapestExplorationTour(line.from, line.between, line.sight, m3, model).empty());
  model.deep_shares = {1.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{1}));
}

TEST(ExplorationTourTest, HedgingOverDeepSharesPicksTheFirstMoveGoodForAll) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002, 0.002};
  TourModel model;
  model.until_m3 = 0.001;
  line.sight[2].front = {0};  // sample 0: only candidate 2 reveals it
  line.sight[0].open = {1};   // sample 1: deep on candidate 0's sight lines only
  // Nothing deep comes to the front: candidate 2 alone (3), no dearer than 0 then 2, and fewer.
  model.deep_shares = {0.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{2}));
  // All of it does: 0 then 2 (3) beats 2 then back to 0 (5).
  model.deep_shares = {1.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 2}));
  // Both possible: starting at 0 costs 3 + 3, at 2 costs 3 + 5. The tour shown is the middle
  // share's (index 1 of 2: the pessimistic one here).
  model.deep_shares = {0.0, 1.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 2}));
  model.deep_shares.clear();
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), std::invalid_argument);
}

TEST(ExplorationTourTest, ChargingWhatIsLeftAfterEachViewRevealsTheMostFirst) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002, 0.010};
  TourModel model;
  model.until_m3 = 0.001;
  line.sight[0].front = {0};  // near, little
  line.sight[3].front = {1};  // far, much
  // 0 then 3: 4 + w * 0.010 left after the first view; 3 then 0: 7 + w * 0.002. Cheapest
  // first below w = 375 per m^3, the far one first above it.
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  model.left_cost_per_m3 = 300.0;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  model.left_cost_per_m3 = 450.0;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{3, 0}));
  // What a view sees through and leaves unknown counts at unrevealed_factor: sample 1 also
  // on candidate 0's open sight lines, so after 0 only half of it is left (4 + w * 0.005
  // against 7 + w * 0.002: the far one first above w = 1000).
  line.sight[0].open = {1};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  model.left_cost_per_m3 = 1100.0;
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{3, 0}));
}

// Unexplained occupied space (a likely undiscovered object) can be charged more per m^3 left
// than unknown space: the tour then goes to it first although the cheapest order would not.
TEST(ExplorationTourTest, AnUrgentSampleIsSeenFirst) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002, 0.002};
  TourModel model;
  model.until_m3 = 0.001;
  line.sight[0].front = {0};
  line.sight[3].front = {1};
  // 0 then 3: 4 + c1 * 0.002 left after the first view; 3 then 0: 7 + c0 * 0.002.
  model.sample_left_cost_per_m3 = {0.0, 1400.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  model.sample_left_cost_per_m3 = {0.0, 1600.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{3, 0}));
  // The same urgency on both: the cheapest order again.
  model.sample_left_cost_per_m3 = {1600.0, 1600.0};
  EXPECT_EQ(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), (std::vector<std::size_t>{0, 3}));
  model.sample_left_cost_per_m3 = {1600.0};  // one cost for two samples
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), std::invalid_argument);
  model.sample_left_cost_per_m3 = {0.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, model), std::invalid_argument);
}

// Two first moves that cost (nearly) the same, as the ring's two neighbours do: within the
// tie margin the one that reveals more now goes first.
TEST(ExplorationTourTest, AmongFirstMovesThatCostTheSameTheMostRevealingGoesFirst) {
  const std::vector<double> m3{0.002, 0.004};
  std::vector<double> from{1.0, 1.0};
  const std::vector<std::vector<double>> between{{0.0, 2.0}, {2.0, 0.0}};
  std::vector<TourSight> sight(2);
  sight[0].front = {0};
  sight[1].front = {1};
  TourModel model;
  model.until_m3 = 0.001;  // both must be taken: 0 -> 1 and 1 -> 0 cost 3 each
  EXPECT_EQ(CheapestExplorationTour(from, between, sight, m3, model), (std::vector<std::size_t>{0, 1}));
  model.first_move_preference = {0.002, 0.004};
  EXPECT_EQ(CheapestExplorationTour(from, between, sight, m3, model), (std::vector<std::size_t>{0, 1}));  // margin 0
  model.tie_margin = 0.1;
  EXPECT_EQ(CheapestExplorationTour(from, between, sight, m3, model), (std::vector<std::size_t>{1, 0}));
  from[1] = 1.5;  // 1 -> 0 now costs 3.5: tied only within a margin of 0.5
  EXPECT_EQ(CheapestExplorationTour(from, between, sight, m3, model), (std::vector<std::size_t>{0, 1}));
  model.tie_margin = 0.6;
  EXPECT_EQ(CheapestExplorationTour(from, between, sight, m3, model), (std::vector<std::size_t>{1, 0}));
  model.first_move_preference = {0.002};  // one value for two candidates
  EXPECT_THROW(CheapestExplorationTour(from, between, sight, m3, model), std::invalid_argument);
  model.first_move_preference = {0.002, 0.004};
  model.tie_margin = -1.0;
  EXPECT_THROW(CheapestExplorationTour(from, between, sight, m3, model), std::invalid_argument);
}

TEST(ExplorationTourTest, BadInputIsRejected) {
  LineOfCandidates line;
  const std::vector<double> m3{0.002};
  line.sight[2].front = {5};  // no such sample
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, TourModel{}), std::invalid_argument);
  EXPECT_THROW(CheapestExplorationTour({}, {}, {}, m3, TourModel{}), std::invalid_argument);
  TourModel negative;
  negative.left_cost_per_m3 = -1.0;
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, negative), std::invalid_argument);
  line.sight.pop_back();  // sight for three of four
  EXPECT_THROW(CheapestExplorationTour(line.from, line.between, line.sight, m3, TourModel{}), std::invalid_argument);
}

TEST(PlannerTest, WithTheExplorationTourGreedyGoesToTheTourFirstView) {
  const estimation::Scene certain = CertainCerealBox();  // satisfied: only unknown space is left
  const auto candidates = Candidates();
  PointOccupancyMap map(
      {}, [](const Eigen::Vector3d& p) { return p.y() < -0.2 || p.x() > 0.4; }, 0.01);
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  config.explore_until_m3 = 0.001;
  config.value_below_threshold = false;
  Planner one_step = MakePlanner(config);
  config.exploration_tour = true;
  Planner touring = MakePlanner(config);
  config.workers = 2;
  Planner touring_two = MakePlanner(config);
  PlanInput input = Input(certain, candidates, 6);
  input.occupancy = &map;

  const Plan plain = one_step.MakePlan(input);
  EXPECT_TRUE(plain.tour.empty());
  const Plan toured = touring.MakePlan(input);
  ASSERT_FALSE(toured.terminate) << toured.reason;
  ASSERT_FALSE(toured.tour.empty());
  EXPECT_EQ(toured.tour.front(), toured.chosen_viewpoint_id);
  EXPECT_EQ(std::set<std::uint32_t>(toured.tour.begin(), toured.tour.end()).size(), toured.tour.size());
  for (std::uint32_t id : toured.tour) EXPECT_NE(id, 6u);  // not the view it stands at
  // The rows are the one-step planner's; only the choice differs.
  for (std::size_t i = 0; i < plain.candidates.size(); ++i)
    ExpectSameEvaluation(plain.candidates[i], toured.candidates[i]);
  const Plan two = touring_two.MakePlan(input);
  EXPECT_EQ(two.tour, toured.tour);  // the same for any worker count
  EXPECT_EQ(two.chosen_viewpoint_id, toured.chosen_viewpoint_id);
  // With an unsatisfied object, the one-step reward chooses (the tour is for unknown space).
  estimation::Scene vague;
  vague.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.05, 0.3));
  PlanInput vague_input = Input(vague, candidates, 6);
  vague_input.occupancy = &map;
  EXPECT_TRUE(touring.MakePlan(vague_input).tour.empty());
}

}  // namespace
}  // namespace nextview::planner
