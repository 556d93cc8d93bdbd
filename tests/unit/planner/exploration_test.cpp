// The planner's exploration of unknown space (beyond the paper): what a view is expected to reveal, what views taken
// leave, the termination.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Candidates;
using testing::CertainCerealBox;
using testing::ExplorationPlanFromOne;
using testing::Hypothesis;
using testing::Id;
using testing::Input;
using testing::MakePlanner;
using testing::Placed;
using testing::Row;

TEST(PlannerTest, ExplorationTermPrefersUnknownSpace) {
  estimation::Scene empty;
  const auto candidates = Candidates();
  // Unknown space only in the far -y half of the table.
  PointOccupancyMap map(
      {}, [](const Eigen::Vector3d& p) { return p.y() < -0.2; }, 0.01);
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  Planner planner = MakePlanner(config);
  PlanInput input = Input(empty, candidates, 3);
  input.occupancy = &map;
  input.view_taken_here = false;  // the prediction alone
  const Plan plan = planner.MakePlan(input);
  ASSERT_NE(plan.chosen_viewpoint_id, 0u);
  // Cameras on the +y side look across the table at the unknown -y strip; each sees some.
  EXPECT_GT(Row(plan, 7).unknown_volume_m3, 0.0);
  EXPECT_GT(Row(plan, 2).unknown_volume_m3, 0.0);
  PlannerConfig off;
  Planner paper = MakePlanner(off);
  const Plan plain = paper.MakePlan(input);
  EXPECT_EQ(Row(plain, 7).unknown_volume_m3, 0.0);
}

// A view reveals only the front of an unknown block (stereo sees surfaces): with a reveal
// depth, what lies deeper behind unknown space no longer counts, so a revisit that would only
// look at the same hidden interior is not rewarded again.
TEST(PlannerTest, ExplorationCountsOnlyTheRevealableFrontOfUnknownSpace) {
  estimation::Scene empty;
  const auto candidates = Candidates();
  PointOccupancyMap map(
      {}, [](const Eigen::Vector3d& p) { return std::abs(p.x()) < 0.1 && std::abs(p.y()) < 0.1 && p.z() < 0.2; }, 0.01);
  PlannerConfig unlimited;
  unlimited.exploration_weight = 1000.0;
  PlannerConfig front = unlimited;
  front.exploration_reveal_depth_m = 0.04;
  PlanInput input = Input(empty, candidates, 3);
  input.occupancy = &map;
  input.view_taken_here = false;  // the prediction alone
  Planner a = MakePlanner(unlimited), b = MakePlanner(front);
  const Plan all = a.MakePlan(input), revealable = b.MakePlan(input);
  for (const std::uint32_t id : {1u, 5u, 7u}) {
    const double whole = Row(all, id).unknown_volume_m3, seen = Row(revealable, id).unknown_volume_m3;
    EXPECT_GT(seen, 0.0) << id;
    EXPECT_LT(seen, 0.7 * whole) << "viewpoint " << id << ": " << seen << " of " << whole << " m^3";
  }
}

// Occupied space that no hypothesis explains is where an object the recognizer missed most
// likely stands: with exploration_unexplained_weight it counts like unknown space, each grid
// cell that holds some as that many unknown cells. The object's own surface is explained, and
// neither a blob floating over space seen free (stereo's mismatches against the background)
// nor one at the table's edge counts. A view that had it in sight and recognised nothing
// there leaves it at exploration_unrevealed_factor, as unknown space.
TEST(PlannerTest, OccupiedSpaceNoObjectExplainsCountsAsWhereAnObjectMayBe) {
  const estimation::Scene certain = CertainCerealBox();
  const auto candidates = Candidates();
  const auto in_box = [](const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  // A standing blob the size of a tin; the known object's own volume.
  const auto standing = [&](const Eigen::Vector3d& p) {
    return in_box(p, {0.205, -0.155, 0.0}, {0.275, -0.085, 0.115}) || in_box(p, {-0.1, 0.06, 0.0}, {0.1, 0.14, 0.28});
  };
  const auto noisy = [&](const Eigen::Vector3d& p) {
    return standing(p) || in_box(p, {-0.3, -0.2, 0.16}, {-0.2, -0.1, 0.22}) ||  // floating
           in_box(p, {0.56, -0.05, 0.0}, {0.6, 0.05, 0.08});                    // at the table's edge
  };
  PointOccupancyMap clean(standing, {}, 0.01), map(noisy, {}, 0.01);
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  config.explore_until_m3 = 0.0001;
  PlanInput input = Input(certain, candidates, 3);
  input.view_taken_here = false;

  input.occupancy = &map;
  Planner off = MakePlanner(config);
  const Plan nothing = off.MakePlan(input);  // nothing unknown and the weight 0: nothing to explore
  EXPECT_EQ(nothing.unexplained_cells, 0u);
  EXPECT_EQ(nothing.revealable_m3, 0.0);
  EXPECT_TRUE(nothing.terminate) << nothing.reason;

  config.exploration_unexplained_weight = 4.0;
  Planner planner = MakePlanner(config);
  const Plan noisy_plan = planner.MakePlan(input);
  input.occupancy = &clean;
  const Plan clean_plan = planner.MakePlan(input);
  // The blob spans 2 x 2 x 3 cells of the 4 cm grid (x 0.20-0.28, y -0.16..-0.08, z 0-0.12).
  EXPECT_EQ(clean_plan.unexplained_cells, 12u);
  EXPECT_EQ(noisy_plan.unexplained_cells, clean_plan.unexplained_cells);
  EXPECT_FALSE(clean_plan.terminate) << clean_plan.reason;
  double most = 0.0;
  std::uint32_t best = 0;
  for (const auto& c : clean_plan.candidates) {
    EXPECT_EQ(c.unknown_volume_m3, Row(noisy_plan, c.viewpoint_id).unknown_volume_m3) << c.viewpoint_id;
    EXPECT_LE(c.unknown_volume_m3, 12 * 4.0 * std::pow(config.exploration_grid_m, 3) + 1e-12);
    if (c.unknown_volume_m3 > most) {
      most = c.unknown_volume_m3;
      best = c.viewpoint_id;
    }
  }
  ASSERT_GT(most, 0.0);
  EXPECT_EQ(clean_plan.revealable_m3, most);

  // That view taken, the blob still unexplained: what it had in sight counts half to others,
  // and nothing to that same view again.
  PlanInput there = Input(certain, candidates, best);
  there.occupancy = &clean;
  const Plan after = planner.MakePlan(there);
  bool some_halved = false;
  for (const auto& c : after.candidates) {
    const auto& before = Row(clean_plan, c.viewpoint_id);
    if (c.status != CandidateStatus::kOk || before.status != CandidateStatus::kOk) continue;
    EXPECT_LE(c.unknown_volume_m3, before.unknown_volume_m3 + 1e-12) << c.viewpoint_id;
    EXPECT_GE(c.unknown_volume_m3, 0.5 * before.unknown_volume_m3 - 1e-12) << c.viewpoint_id;
    some_halved = some_halved || c.unknown_volume_m3 < before.unknown_volume_m3 - 1e-12;
  }
  EXPECT_TRUE(some_halved);
  input.views_taken = after.views_taken;
  EXPECT_EQ(Row(planner.MakePlan(input), best).unknown_volume_m3, 0.0);
  input.views_taken = {};

  // An object found there explains it: nothing left to explore.
  estimation::Scene found = certain;
  found.objects.push_back(Hypothesis(2, Placed({0.25, -0.11, 0.06}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
  input.belief = &found;
  const Plan explained = planner.MakePlan(input);
  EXPECT_EQ(explained.unexplained_cells, 0u);
  EXPECT_EQ(explained.revealable_m3, 0.0);
}

// The exploration termination looks ahead: it holds out while some candidate would still
// reveal unknown space. Unknown space a view taken saw through and left unknown (stereo found
// nothing there to carve up to) is worth nothing to that view again and half to any other, so
// neither a wasted move nor space no view can reveal decides it. Views are carried from plan
// to plan.
TEST(PlannerTest, ExplorationEndsWhenNoCandidateWouldRevealMore) {
  const estimation::Scene certain = CertainCerealBox();  // one object known well: only exploration holds the search up
  const auto candidates = Candidates();
  PointOccupancyMap map(
      {}, [](const Eigen::Vector3d& p) { return p.y() < -0.2; }, 0.01);
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  config.explore_until_m3 = 0.001;
  Planner planner = MakePlanner(config);
  PlanInput input = Input(certain, candidates, 3);
  input.occupancy = &map;
  input.view_taken_here = false;

  const Plan unexplored = planner.MakePlan(input);
  EXPECT_FALSE(unexplored.terminate) << unexplored.reason;
  EXPECT_GT(unexplored.unknown_workspace_m3, 0.0);
  EXPECT_GT(unexplored.revealable_m3, config.explore_until_m3);
  double most = 0.0;
  for (const auto& c : unexplored.candidates) most = std::max(most, c.unknown_volume_m3);
  EXPECT_EQ(unexplored.revealable_m3, most);
  EXPECT_TRUE(unexplored.views_taken.empty());

  // The view the plan chose is taken and leaves the strip unknown: it is remembered with what
  // it saw through, also when the next plan is made from elsewhere without a view.
  const std::uint32_t best = unexplored.chosen_viewpoint_id;
  ASSERT_NE(best, 0u);
  PlanInput there = Input(certain, candidates, best);
  there.occupancy = &map;
  const Plan after_one = planner.MakePlan(there);
  EXPECT_EQ(after_one.unknown_workspace_m3, unexplored.unknown_workspace_m3);  // the map is the same
  ASSERT_EQ(after_one.views_taken.size(), 1u);
  const auto& saw = after_one.views_taken[0].saw_through;
  EXPECT_GT(std::count(saw.begin(), saw.end(), 1), 0);
  EXPECT_LT(after_one.revealable_m3, unexplored.revealable_m3);
  input.views_taken = after_one.views_taken;
  const Plan remembered = planner.MakePlan(input);
  ASSERT_EQ(remembered.views_taken.size(), 1u);
  EXPECT_EQ(remembered.views_taken[0].saw_through, saw);
  EXPECT_EQ(Row(remembered, best).unknown_volume_m3, 0.0);  // the same view again: nothing new
  EXPECT_NE(remembered.chosen_viewpoint_id, best);
  // Another view that sees part of the same strip: that part counts half now.
  bool some_halved = false;
  for (const auto& c : remembered.candidates) {
    if (c.viewpoint_id == best || c.status != CandidateStatus::kOk) continue;
    const double before = Row(unexplored, c.viewpoint_id).unknown_volume_m3;
    EXPECT_LE(c.unknown_volume_m3, before + 1e-12) << c.viewpoint_id;
    EXPECT_GE(c.unknown_volume_m3, 0.5 * before - 1e-12) << c.viewpoint_id;
    some_halved = some_halved || c.unknown_volume_m3 < before - 1e-12;
  }
  EXPECT_TRUE(some_halved);

  // Every viewpoint taken in turn, and a view that leaves space unknown takes all its promise:
  // nothing left that a view could reveal, so it terminates.
  config.exploration_unrevealed_factor = 0.0;
  Planner strict = MakePlanner(config);
  std::vector<TakenView> views;
  Plan last;
  for (const auto& c : candidates) {
    PlanInput at = Input(certain, candidates, c.viewpoint_id);
    at.occupancy = &map;
    at.views_taken = views;
    last = strict.MakePlan(at);
    views = last.views_taken;
  }
  EXPECT_EQ(views.size(), candidates.size());
  EXPECT_TRUE(last.terminate);
  EXPECT_EQ(last.reason, "every object is satisfied and the workspace explored");
  EXPECT_EQ(last.revealable_m3, 0.0);
  EXPECT_GT(last.unknown_workspace_m3, 0.0);  // still unknown, but no view reveals it

  // Without exploration there is nothing to remember.
  Planner paper = MakePlanner();
  const Plan plain = paper.MakePlan(there);
  EXPECT_EQ(plain.revealable_m3, -1.0);
  EXPECT_TRUE(plain.views_taken.empty());
}

// Unknown space a view had behind occupied space when it was taken is not that view's to
// reveal later, when another view has carved what blocked it: stereo's junk (mismatches that
// float in free space) comes back from the same pose. Before, two views that unblocked each
// other's sight lines were taken by turns to the step limit. Other views are not discounted
// for it: the view never saw the space.
TEST(PlannerTest, SpaceHiddenFromATakenViewIsNotItsToRevealAgain) {
  const estimation::Scene certain = CertainCerealBox();
  const auto candidates = Candidates();
  const auto unknown = [](const Eigen::Vector3d& p) { return p.y() < -0.2; };
  PlannerConfig config;
  config.exploration_weight = 1000.0;
  config.explore_until_m3 = 0.001;
  Planner planner = MakePlanner(config);

  // Which view reveals the most of the strip from an open map.
  PointOccupancyMap carved({}, unknown, 0.01);
  PlanInput fresh = Input(certain, candidates, 1);
  fresh.occupancy = &carved;
  fresh.view_taken_here = false;
  const Plan open = planner.MakePlan(fresh);
  std::uint32_t best = 0;
  double most = 0.0;
  for (const auto& c : open.candidates)
    if (c.status == CandidateStatus::kOk && c.unknown_volume_m3 > most) {
      most = c.unknown_volume_m3;
      best = c.viewpoint_id;
    }
  ASSERT_NE(best, 0u);
  ASSERT_GT(most, config.explore_until_m3);

  // That view is taken with junk right before its lens: every sight line blocked.
  const Eigen::Vector3d eye = candidates.at(best - 1).X_world_camera.translation();
  PointOccupancyMap junk([eye](const Eigen::Vector3d& p) { return (p - eye).norm() < 0.2; }, unknown, 0.01);
  PlanInput there = Input(certain, candidates, best);
  there.occupancy = &junk;
  const Plan taken = planner.MakePlan(there);
  ASSERT_EQ(taken.views_taken.size(), 1u);
  const auto& marks = taken.views_taken[0].saw_through;
  EXPECT_EQ(std::count(marks.begin(), marks.end(), TakenView::kSawThrough), 0);
  EXPECT_GT(std::count(marks.begin(), marks.end(), TakenView::kHiddenFromIt), 0);

  // Another view carves the junk: the taken view has nothing to reveal, the others all they had.
  fresh.views_taken = taken.views_taken;
  const Plan after = planner.MakePlan(fresh);
  EXPECT_EQ(Row(after, best).unknown_volume_m3, 0.0);
  for (const auto& c : after.candidates) {
    if (c.viewpoint_id == best || c.status != CandidateStatus::kOk) continue;
    EXPECT_EQ(c.unknown_volume_m3, Row(open, c.viewpoint_id).unknown_volume_m3) << c.viewpoint_id;
  }
}

// Stereo measures only what both cameras see: unknown space in the left camera's sight but in
// the right one's shadow (here junk right at the right lens) is not the view's to reveal.
TEST(PlannerTest, UnknownSpaceCountsOnlyWhereBothStereoCamerasSeeIt) {
  const estimation::Scene certain = CertainCerealBox();
  const auto candidates = Candidates();
  const auto unknown = [](const Eigen::Vector3d& p) { return p.y() < -0.2; };
  const auto volume = [&](bool stereo, const PointOccupancyMap& map, std::uint32_t id) {
    PlannerConfig config;
    config.exploration_stereo_sight = stereo;
    return Row(ExplorationPlanFromOne(certain, candidates, map, config), id).unknown_volume_m3;
  };
  PointOccupancyMap open({}, unknown, 0.01);
  std::uint32_t best = 0;
  double most = 0.0;
  for (std::uint32_t id = 2; id <= candidates.size(); ++id)
    if (volume(false, open, id) > most) {
      most = volume(false, open, id);
      best = id;
    }
  ASSERT_NE(best, 0u);
  // The strip of the left image outside the right one's.
  const double stereo_open = volume(true, open, best);
  EXPECT_GT(stereo_open, 0.5 * most);
  EXPECT_LT(stereo_open, most);

  // Junk around the right lens: the left camera's sight lines pass 10 cm and more beside it.
  const auto& X = candidates.at(best - 1).X_world_camera;
  const Eigen::Vector3d right_eye = X * Eigen::Vector3d(PlannerConfig{}.camera.baseline_m, 0.0, 0.0);
  PointOccupancyMap shadowed([right_eye](const Eigen::Vector3d& p) { return (p - right_eye).norm() < 0.05; }, unknown,
                             0.01);
  EXPECT_EQ(volume(false, shadowed, best), most);
  EXPECT_EQ(volume(true, shadowed, best), 0.0);
}

// Objects stand on the table or on each other: unknown space above space seen free cannot hide
// one (exploration_support_step_m), unknown space down to the table can.
TEST(PlannerTest, UnknownSpaceAboveFreeSpaceHidesNoObject) {
  const estimation::Scene certain = CertainCerealBox();
  const auto candidates = Candidates();
  const auto volumes = [&](double support_step_m, const PointOccupancyMap& map) {
    PlannerConfig config;
    config.exploration_support_step_m = support_step_m;
    std::vector<double> out;
    for (const auto& c : ExplorationPlanFromOne(certain, candidates, map, config).candidates)
      out.push_back(c.unknown_volume_m3);
    return out;
  };
  const auto sum = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); };
  // A slab of unknown space 10-20 cm above the table, free below: nothing to hide an object in.
  const auto slab = [](const Eigen::Vector3d& p) { return p.y() < -0.1 && p.z() > 0.1 && p.z() < 0.2; };
  const PointOccupancyMap floating({}, slab, 0.01);
  EXPECT_GT(sum(volumes(0.0, floating)), 0.0);
  EXPECT_EQ(sum(volumes(0.02, floating)), 0.0);
  // The same slab with unknown space under it down to the table: it counts as before.
  const auto standing = [](const Eigen::Vector3d& p) { return p.y() < -0.1 && p.z() < 0.2; };
  const PointOccupancyMap resting({}, standing, 0.01);
  EXPECT_EQ(volumes(0.02, resting), volumes(0.0, resting));
  EXPECT_GT(sum(volumes(0.02, resting)), sum(volumes(0.0, floating)));
}

}  // namespace
}  // namespace nextview::planner
