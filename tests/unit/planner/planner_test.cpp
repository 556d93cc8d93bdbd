// The planner's core (issue 7): predicted observations, value, policies, workers, bad input.
#include "components/planner/planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "planner_test_util.hpp"

namespace nextview::planner {
namespace {

using estimation::ClassId;
using testing::Candidates;
using testing::Hypothesis;
using testing::Placed;

const sim::ObjectDatabase& Db() { return testing::TestDatabase(NEXTVIEW_PLANNER_TEST_DB); }

ClassId Id(const char* name) { return Db().Get(name).id; }

Planner MakePlanner(PlannerConfig config = {}) {
  return Planner(config, estimation::EstimationConfig{}, perception::MeasurementModel::Default(), Db());
}

const CandidateEvaluation& Row(const Plan& plan, std::uint32_t id) {
  for (const auto& c : plan.candidates)
    if (c.viewpoint_id == id) return c;
  throw std::runtime_error("no candidate " + std::to_string(id));
}

const ObjectPrediction& ObjectRow(const CandidateEvaluation& e, estimation::InstanceId id) {
  for (const auto& o : e.objects)
    if (o.instance_id == id) return o;
  throw std::runtime_error("no object " + std::to_string(id));
}

PlanInput Input(const estimation::Scene& belief, const std::vector<Candidate>& candidates, std::uint32_t from_id) {
  PlanInput input;
  input.belief = &belief;
  input.candidates = candidates;
  input.current_viewpoint_id = from_id;
  input.X_world_camera = candidates.at(from_id - 1).X_world_camera;
  return input;
}

/// A plan from viewpoint 1 with exploration on (`config` otherwise) over `map`, that view not
/// taken (nothing marked as seen through from it).
Plan ExplorationPlanFromOne(const estimation::Scene& belief, const std::vector<Candidate>& candidates,
                            const OccupancyMap& map, PlannerConfig config) {
  config.exploration_weight = 1000.0;
  PlanInput input = Input(belief, candidates, 1);
  input.occupancy = &map;
  input.view_taken_here = false;
  return MakePlanner(config).MakePlan(input);
}

void ExpectSameEvaluation(const CandidateEvaluation& a, const CandidateEvaluation& b) {
  EXPECT_EQ(a.viewpoint_id, b.viewpoint_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.expected_entropy, b.expected_entropy);
  EXPECT_EQ(a.value, b.value);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.lookahead_value, b.lookahead_value);
}

// --- look-alikes -----------------------------------------------------------------------------

// An upright soup box, blue or green (the same grey print), shows its wide faces to +y and -y;
// two cereal boxes wall off the -y face. Only the +y side sees enough of it to tell the colours
// apart (and to pin its pose), so the planner must go there, not to the mirrored -y side.
// Without transition noise and with walls already certain, only the soup box has anything to gain.
TEST(PlannerTest, GoesToTheSideThatTellsLookAlikesApart) {
  estimation::Scene belief;
  belief.objects.push_back(
      Hypothesis(1, Placed({0, 0, 0.08}, 0.0), {{Id("soup_box_blue"), 0.5}, {Id("soup_box_green"), 0.5}}, 0.01, 0.1));
  belief.objects.push_back(Hypothesis(2, Placed({-0.1, -0.09, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
  belief.objects.push_back(Hypothesis(3, Placed({0.1, -0.09, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
  const auto candidates = Candidates();
  estimation::EstimationConfig still;
  still.motion_sigma_xy_m = 0;
  still.motion_sigma_yaw_rad = 0;
  Planner planner(PlannerConfig{}, still, perception::MeasurementModel::Default(), Db());
  const Plan plan = planner.MakePlan(Input(belief, candidates, 1));

  ASSERT_FALSE(plan.terminate) << plan.reason;
  const Eigen::Vector3d chosen = candidates.at(plan.chosen_viewpoint_id - 1).X_world_camera.translation();
  EXPECT_GT(chosen.y(), 0.2) << "chose viewpoint " << plan.chosen_viewpoint_id;
  // Mirror pairs about the x axis: 2 <-> 8, 3 <-> 7, 4 <-> 6 (same cost from viewpoint 1).
  for (const auto& [open, walled] : {std::pair{2u, 8u}, {3u, 7u}, {4u, 6u}}) {
    const auto& a = ObjectRow(Row(plan, open), 1);
    const auto& b = ObjectRow(Row(plan, walled), 1);
    EXPECT_NEAR(Row(plan, open).cost, Row(plan, walled).cost, 1e-9);
    EXPECT_NEAR(a.visible_features, b.visible_features, 0.25 * a.visible_features) << open << " vs " << walled;
    EXPECT_GT(a.unoccluded_features, 1.5 * b.unoccluded_features) << open << " vs " << walled;
    EXPECT_LT(a.expected_entropy, b.expected_entropy - 0.3) << open << " vs " << walled;
  }
}

// The class part of the value: the Eq. 13 bound of a blue-or-green hypothesis exceeds that of
// a single-class one at the same pose by its class entropy (log 2 at 50/50). A predicted
// detection removes most of it only where colour is seen on enough features: broadside
// (viewpoint 3) more than end-on (viewpoint 1), and not at all for a colour-blind recognizer.
TEST(PlannerTest, ClassEntropyDropsOnlyWhereTheObjectIsSeenWell) {
  const Eigen::Isometry3d X = Placed({0, 0, 0.08}, 0.0);
  estimation::Scene pair;
  pair.objects.push_back(Hypothesis(1, X, {{Id("soup_box_blue"), 0.5}, {Id("soup_box_green"), 0.5}}, 0.01, 0.1));
  estimation::Scene single;
  single.objects.push_back(Hypothesis(1, X, {{Id("soup_box_blue"), 1.0}}, 0.01, 0.1));
  const auto candidates = Candidates();
  PlannerConfig blind;
  blind.colour_discrimination = 0.0;  // a recognizer without colour: look-alikes stay ambiguous
  Planner with_colour = MakePlanner();
  Planner without_colour = MakePlanner(blind);
  const Plan p = with_colour.MakePlan(Input(pair, candidates, 5));
  const Plan s = with_colour.MakePlan(Input(single, candidates, 5));
  const Plan b = without_colour.MakePlan(Input(pair, candidates, 5));
  const auto class_part = [&](const Plan& plan, std::uint32_t id) {
    return Row(plan, id).expected_entropy - Row(s, id).expected_entropy;
  };
  const double ambiguity = std::log(2.0);
  EXPECT_NEAR(Row(p, 3).objects[0].prior_entropy - Row(s, 3).objects[0].prior_entropy, ambiguity, 1e-9);
  EXPECT_LT(class_part(p, 3), 0.5 * ambiguity);
  EXPECT_GT(class_part(b, 3), 0.95 * ambiguity);
  EXPECT_LT(class_part(p, 3), class_part(p, 1) - 0.05);
}

// --- occlusion -------------------------------------------------------------------------------

// A salt box hidden behind a cereal box from viewpoint 1's side: the viewpoints behind the
// cereal box predict few unoccluded features and little value for it; without the cereal box
// they predict many.
TEST(PlannerTest, OcclusionReducesTheValueOfViewpointsBehindAnotherObject) {
  const auto salt = Hypothesis(1, Placed({-0.05, 0, 0.07}, 0.0), {{Id("salt_box"), 1.0}}, 0.02, 0.2);
  const auto cereal =
      Hypothesis(2, Placed({0.12, 0, 0.14}, estimation::kPi / 2), {{Id("cereal_corn"), 1.0}}, 0.002, 0.01);
  estimation::Scene hidden;
  hidden.objects.push_back(salt);
  hidden.objects.push_back(cereal);
  estimation::Scene open;
  open.objects.push_back(salt);
  const auto candidates = Candidates();
  Planner planner = MakePlanner();
  const Plan with_occluder = planner.MakePlan(Input(hidden, candidates, 5));
  const Plan without = planner.MakePlan(Input(open, candidates, 5));

  const auto& behind = ObjectRow(Row(with_occluder, 1), 1);  // camera on +x, cereal box in between
  const auto& free_view = ObjectRow(Row(without, 1), 1);
  EXPECT_GT(behind.visible_features, 10.0);
  EXPECT_NEAR(behind.visible_features, free_view.visible_features, 1e-9);
  EXPECT_LT(behind.unoccluded_features, 0.3 * behind.visible_features);
  EXPECT_NEAR(free_view.unoccluded_features, free_view.visible_features, 1e-9);
  EXPECT_LT(behind.detection_probability, free_view.detection_probability);
  EXPECT_GT(behind.expected_entropy, free_view.expected_entropy + 1.0);
  // From the far side (viewpoint 5, camera on -x) nothing is in the way.
  const auto& other_side = ObjectRow(Row(with_occluder, 4), 1);
  EXPECT_GT(other_side.unoccluded_features, 0.8 * other_side.visible_features);
  EXPECT_LT(other_side.expected_entropy, behind.expected_entropy - 1.0);
}

TEST(PlannerTest, OccupiedSpaceOccludesToo) {
  estimation::Scene belief;
  belief.objects.push_back(Hypothesis(1, Placed({0, 0, 0.07}, 0.0), {{Id("salt_box"), 1.0}}, 0.02, 0.2));
  const auto candidates = Candidates();
  // A wall of occupied space between the object and viewpoint 1 (x = 0.3, any y, z < 0.4).
  PointOccupancyMap wall([](const Eigen::Vector3d& p) { return p.x() > 0.28 && p.x() < 0.32 && p.z() < 0.4; }, {},
                         0.01);
  Planner planner = MakePlanner();
  PlanInput input = Input(belief, candidates, 5);
  const Plan free_plan = planner.MakePlan(input);
  input.occupancy = &wall;
  const Plan walled = planner.MakePlan(input);
  EXPECT_LT(ObjectRow(Row(walled, 1), 1).unoccluded_features, 1.0);
  EXPECT_GT(ObjectRow(Row(free_plan, 1), 1).unoccluded_features, 10.0);
  // Viewpoint 5's side is untouched by the wall.
  EXPECT_EQ(Row(walled, 4).expected_entropy, Row(free_plan, 4).expected_entropy);
}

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
  estimation::Scene certain;
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  estimation::Scene certain;  // one object known well: only exploration holds the search up
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  estimation::Scene certain;
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  estimation::Scene certain;
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  estimation::Scene certain;
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  estimation::Scene certain;  // satisfied: only unknown space is left
  certain.objects.push_back(Hypothesis(1, Placed({0.0, 0.1, 0.14}, 0.0), {{Id("cereal_corn"), 1.0}}, 0.0005, 0.002));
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
  input.reachable = [](const Candidate& c) { return c.viewpoint_id != 4; };
  const Plan plan = planner.MakePlan(input);
  EXPECT_EQ(Row(plan, 2).status, CandidateStatus::kUnreachable);
  EXPECT_NE(Row(plan, 2).reason.find("not finite"), std::string::npos);
  EXPECT_EQ(Row(plan, 4).status, CandidateStatus::kUnreachable);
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
