// Recognize's stages called alone on synthetic input (no database, no rendering): rigid fit,
// inlier test, Gauss-Newton refinement (free and resting), stereo matching, patch disparity.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "components/recognizer/pose_fitting.hpp"
#include "components/recognizer/stereo_matching.hpp"

namespace nextview::recognizer {
namespace {

RectifiedStereo Stereo() { return MakeRectifiedStereo({sim::CameraIntrinsics{}, 0.12}); }

Eigen::Isometry3d ObjectPose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.05, -0.02, 0.8);
  return X;
}

/// Model points on the object's face towards the camera (object -z, as ObjectPose turns it),
/// and the view's points exactly where X_camera_object puts them.
struct Scene {
  std::vector<ModelPoint> model;
  std::vector<StereoPoint> points;
  std::vector<Correspondence> correspondences;
};
Scene MakeScene(const Eigen::Isometry3d& X_camera_object, const RectifiedStereo& stereo) {
  Scene scene;
  const auto& K = stereo.intrinsics;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      ModelPoint f;
      f.p_object_m = Eigen::Vector3f(-0.04f + 0.02f * i, -0.04f + 0.02f * j, -0.03f + 0.005f * ((i + j) % 3));
      f.n_object = Eigen::Vector3f(0, 0, -1);
      const Eigen::Vector3d q = X_camera_object * f.p_object_m.cast<double>();
      StereoPoint p;
      p.u = K.fx * q.x() / q.z() + K.cx;
      p.v = K.fy * q.y() / q.z() + K.cy;
      p.d = stereo.fx_baseline_px_m / q.z();
      p.p_camera_m = q;
      p.has_depth = (i + j) % 4 != 0;  // some by image position only
      const int index = static_cast<int>(scene.model.size());
      scene.correspondences.push_back({index, index});
      scene.model.push_back(f);
      scene.points.push_back(p);
    }
  return scene;
}

Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& X) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, -1, 0.5).normalized()).toRotationMatrix();
  D.translation() = Eigen::Vector3d(0.004, -0.003, 0.006);
  return D * X;
}

TEST(FitRigid, RecoversARigidTransformExactly) {
  const Eigen::Isometry3d X = ObjectPose();
  const std::vector<Eigen::Vector3d> from = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.07, 0.02}, {0.03, -0.05, 0.09}};
  std::vector<Eigen::Vector3d> to;
  for (const auto& p : from) to.push_back(X * p);
  EXPECT_TRUE(FitRigid(from, to).isApprox(X, 1e-12));
}

TEST(IsInlier, RejectsAFeatureFacingAwayFromTheCamera) {
  const RectifiedStereo stereo = Stereo();
  const RecognizerConfig config;
  Scene scene = MakeScene(ObjectPose(), stereo);
  const FitContext context{scene.model, scene.points, stereo, config};
  EXPECT_TRUE(IsInlier(context, ObjectPose(), scene.model[1], scene.points[1]));
  ModelPoint away = scene.model[1];
  away.n_object = -away.n_object;
  EXPECT_FALSE(IsInlier(context, ObjectPose(), away, scene.points[1]));
}

TEST(CollectInliers, KeepsTheFirstCorrespondenceOfEachPoint) {
  const RectifiedStereo stereo = Stereo();
  const RecognizerConfig config;
  Scene scene = MakeScene(ObjectPose(), stereo);
  scene.model.push_back(scene.model[3]);  // a copy of feature 3 (a repeated print)
  std::vector<Correspondence> correspondences = scene.correspondences;
  correspondences.push_back({3, static_cast<int>(scene.model.size()) - 1});
  const FitContext context{scene.model, scene.points, stereo, config};
  const auto inliers = CollectInliers(context, ObjectPose(), correspondences);
  ASSERT_EQ(inliers.size(), scene.points.size());
  EXPECT_EQ(inliers[3].feature, 3);
}

TEST(RefinePose, ConvergesToTheTruePoseFromANearbyOne) {
  const RectifiedStereo stereo = Stereo();
  const RecognizerConfig config;
  const Eigen::Isometry3d X_true = ObjectPose();
  const Scene scene = MakeScene(X_true, stereo);
  const FitContext context{scene.model, scene.points, stereo, config};
  const Eigen::Isometry3d X = RefinePose(context, Perturbed(X_true), scene.correspondences);
  EXPECT_LT((X.translation() - X_true.translation()).norm(), 1e-7);
  EXPECT_LT(Eigen::AngleAxisd(X.linear() * X_true.linear().transpose()).angle(), 1e-7);
}

TEST(RefinePose, TurnsOnlyAboutTheGivenAxis) {
  const RectifiedStereo stereo = Stereo();
  const RecognizerConfig config;
  const Eigen::Isometry3d X_true = ObjectPose();
  const Scene scene = MakeScene(X_true, stereo);
  const FitContext context{scene.model, scene.points, stereo, config};
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, -1.0, 0.2).normalized();
  const Eigen::Isometry3d X0 = Perturbed(X_true);
  const Eigen::Isometry3d X = RefinePose(context, X0, scene.correspondences, &up);
  // Rotation only about `up`: the relative rotation's axis is `up` (or there is none).
  const Eigen::AngleAxisd turn(X.linear() * X0.linear().transpose());
  EXPECT_GT(turn.angle(), 1e-4) << "the fit did turn";
  EXPECT_NEAR(std::abs(turn.axis().dot(up)), 1.0, 1e-9);
  EXPECT_LT((X.translation() - X_true.translation()).norm(), (X0.translation() - X_true.translation()).norm());
}

cv::Mat Descriptors(const std::vector<float>& firsts) {
  cv::Mat d(static_cast<int>(firsts.size()), 128, CV_32F, cv::Scalar(0));
  for (int i = 0; i < d.rows; ++i) d.at<float>(i, 0) = firsts[static_cast<std::size_t>(i)];
  return d;
}

TEST(MatchStereo, PairsAKeypointWithTheNearestDescriptorOnItsRowAndTriangulates) {
  const RectifiedStereo stereo = Stereo();
  const RecognizerConfig config;
  ImageFeatures left, right;
  left.keypoints = {cv::KeyPoint(300.f, 200.f, 4.f), cv::KeyPoint(100.f, 50.f, 4.f)};
  left.descriptors = Descriptors({10.f, 10.f});
  // The right partner of the first (20 px disparity, half a row off), a far worse look-alike
  // on its row, and one on another row that would fit the second.
  right.keypoints = {cv::KeyPoint(280.f, 200.5f, 4.f), cv::KeyPoint(250.f, 200.f, 4.f), cv::KeyPoint(90.f, 60.f, 4.f)};
  right.descriptors = Descriptors({11.f, 90.f, 10.f});
  std::vector<StereoPoint> points = MatchStereo(left, right, stereo, config);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].left_index, 0);
  EXPECT_DOUBLE_EQ(points[0].d, 20.0);
  EXPECT_DOUBLE_EQ(points[0].v, 200.25);
  EXPECT_NEAR(points[0].p_camera_m.z(), stereo.fx_baseline_px_m / 20.0, 1e-12);
  AppendUnpairedKeypoints(left.keypoints, points);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].left_index, 1);
  EXPECT_FALSE(points[1].has_depth);
}

TEST(PatchDisparity, FindsTheShiftOfATextureAndNothingOnAFlatOne) {
  cv::Mat left(60, 200, CV_8UC1), right(60, 200, CV_8UC1);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> grey(0, 255);
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) left.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(grey(rng));
  constexpr int kShift_px = 17;  // right(x) = left(x + shift): disparity 17
  for (int y = 0; y < right.rows; ++y)
    for (int x = 0; x < right.cols; ++x)
      right.at<std::uint8_t>(y, x) = left.at<std::uint8_t>(y, std::min(left.cols - 1, x + kShift_px));
  const auto d = PatchDisparity(left, right, 120, 30, 2.0, 80.0, 5, 0.9, 0.05);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, kShift_px, 0.1);
  const cv::Mat flat(60, 200, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(PatchDisparity(flat, flat, 120, 30, 2.0, 80.0, 5, 0.9, 0.05).has_value());
}

}  // namespace
}  // namespace nextview::recognizer
