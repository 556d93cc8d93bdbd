// The planner's predicted observations: look-alikes told apart, occlusion by other objects and by occupied
// space.
#include <gtest/gtest.h>

#include <cmath>

#include "planner_test_helpers.hpp"

namespace nextview::planner {
namespace {

using testing::Candidates;
using testing::Db;
using testing::Hypothesis;
using testing::Id;
using testing::Input;
using testing::MakePlanner;
using testing::ObjectRow;
using testing::Placed;
using testing::Row;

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

}  // namespace
}  // namespace nextview::planner
