// planner/viewpoint_markers' geometry without DDS: frusta from the planner's intrinsics, the
// reward colour map, the chosen candidate and those not evaluated.
#include "components/planner/viewpoint_markers.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace nextview::planner {
namespace {

const sim::CameraIntrinsics kIntrinsics{640, 480, 525.0, 525.0, 319.5, 239.5};

TEST(FrustumLines, EightLinesFromTheOpticalCentreToTheImageCornersAndAroundThem) {
  const Eigen::Isometry3d X_world_camera =
      Eigen::Translation3d(0.5, -0.2, 0.4) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const auto lines = FrustumLines(X_world_camera, kIntrinsics, 0.1);
  ASSERT_EQ(lines.size(), 16u);
  const Eigen::Isometry3d X_camera_world = X_world_camera.inverse();
  const Eigen::Vector2d corners[4] = {{-0.5, -0.5}, {639.5, -0.5}, {639.5, 479.5}, {-0.5, 479.5}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((lines[2 * i] - X_world_camera.translation()).norm(), 1e-12);  // from the optical centre
    const Eigen::Vector3d p_camera = X_camera_world * lines[2 * i + 1];
    EXPECT_NEAR(p_camera.z(), 0.1, 1e-12);                                      // at the depth, along the optical axis
    EXPECT_LT((kIntrinsics.Project(p_camera) - corners[i]).norm(), 1e-9) << i;  // onto the image's corner
    // The rectangle: each edge joins two neighbouring corners.
    EXPECT_LT((lines[8 + 2 * i] - lines[2 * i + 1]).norm(), 1e-12);
    EXPECT_LT((lines[8 + 2 * i + 1] - lines[2 * ((i + 1) % 4) + 1]).norm(), 1e-12);
  }
}

TEST(RewardColour, MonotoneFromBlueToRed) {
  double last_r = -1, last_b = 2;
  for (double t = 0.0; t <= 1.0; t += 0.1) {
    const Rgb c = RewardColour(t);
    EXPECT_GT(c.r, last_r);
    EXPECT_LT(c.b, last_b);
    last_r = c.r;
    last_b = c.b;
  }
  EXPECT_EQ(RewardColour(-3).r, RewardColour(0).r);  // clamped
  EXPECT_EQ(RewardColour(7).r, RewardColour(1).r);
}

CandidateEvaluation Row(std::uint32_t id, double reward, CandidateStatus status = CandidateStatus::kOk) {
  CandidateEvaluation e;
  e.viewpoint_id = id;
  e.reward = reward;
  e.status = status;
  return e;
}

std::vector<Candidate> Ring(int n) {
  std::vector<Candidate> candidates;
  for (int i = 1; i <= n; ++i)
    candidates.push_back(
        {static_cast<std::uint32_t>(i), sim::LookAt({std::cos(i), std::sin(i), 0.5}, Eigen::Vector3d::Zero()), true});
  return candidates;
}

TEST(ViewpointGlyphs, ColouredByNormalisedRewardChosenHighlightedUnreachableGrey) {
  Plan plan;
  plan.candidates = {Row(1, -5.0),
                     Row(2, -3.0),
                     Row(3, -1.0),
                     Row(4, 0.0, CandidateStatus::kUnreachable),
                     Row(5, 0.0, CandidateStatus::kFailed),
                     Row(6, -2.0)};
  plan.chosen_viewpoint_id = 2;
  const auto candidates = Ring(6);
  const FrustumStyle style;
  const auto glyphs = MakeViewpointGlyphs(plan, candidates, kIntrinsics, style);
  ASSERT_EQ(glyphs.size(), 6u);
  EXPECT_DOUBLE_EQ(glyphs[0].normalised_reward, 0.0);
  EXPECT_DOUBLE_EQ(glyphs[1].normalised_reward, 0.5);
  EXPECT_DOUBLE_EQ(glyphs[2].normalised_reward, 1.0);
  EXPECT_DOUBLE_EQ(glyphs[5].normalised_reward, 0.75);
  // Higher reward, redder: 1 < 6 < 3 (2 is the chosen one).
  EXPECT_LT(glyphs[0].colour.r, glyphs[5].colour.r);
  EXPECT_LT(glyphs[5].colour.r, glyphs[2].colour.r);
  EXPECT_GT(glyphs[0].colour.b, glyphs[2].colour.b);
  EXPECT_TRUE(glyphs[1].chosen);
  EXPECT_EQ(glyphs[1].colour.g, kChosenColour.g);
  EXPECT_EQ(glyphs[1].line_width_m, style.chosen_line_width_m);
  EXPECT_GT(style.chosen_line_width_m, style.line_width_m);
  for (const std::size_t i : {0u, 2u, 3u, 4u, 5u}) {
    EXPECT_FALSE(glyphs[i].chosen);
    EXPECT_EQ(glyphs[i].line_width_m, style.line_width_m);
  }
  for (const std::size_t i : {3u, 4u}) {
    EXPECT_EQ(glyphs[i].colour.r, kNotEvaluatedColour.r);
    EXPECT_EQ(glyphs[i].colour.g, kNotEvaluatedColour.g);
    EXPECT_EQ(glyphs[i].normalised_reward, -1.0);
  }
  EXPECT_EQ(glyphs[0].label, "1: -5.00");
  EXPECT_EQ(glyphs[3].label, "4: unreachable");
  EXPECT_EQ(glyphs[4].label, "5: failed");
  for (std::size_t i = 0; i < glyphs.size(); ++i) {
    EXPECT_EQ(glyphs[i].viewpoint_id, i + 1);
    EXPECT_EQ(glyphs[i].lines_world_m, FrustumLines(candidates[i].X_world_camera, kIntrinsics, style.depth_m));
    EXPECT_GT(glyphs[i].label_world_m.z(), candidates[i].X_world_camera.translation().z());
  }
}

TEST(ViewpointGlyphs, EqualRewardsAreAllTopAndATerminatingPlanHighlightsNone) {
  Plan plan;
  plan.candidates = {Row(1, -2.0), Row(2, -2.0)};
  plan.terminate = true;
  const auto glyphs = MakeViewpointGlyphs(plan, Ring(2), kIntrinsics);
  ASSERT_EQ(glyphs.size(), 2u);
  for (const auto& g : glyphs) {
    EXPECT_DOUBLE_EQ(g.normalised_reward, 1.0);
    EXPECT_FALSE(g.chosen);
  }
}

TEST(ViewpointGlyphs, ARowWithoutItsCandidateIsLeftOut) {
  Plan plan;
  plan.candidates = {Row(1, -2.0), Row(9, -1.0)};
  EXPECT_EQ(MakeViewpointGlyphs(plan, Ring(2), kIntrinsics).size(), 1u);
}

}  // namespace
}  // namespace nextview::planner
