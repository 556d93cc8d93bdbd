// The camera's tf frames: the stereo transform agrees with the right camera's P (the sign of
// the baseline), and only a camera that moves itself puts its pose on /tf.
#include "components/camera/frames.hpp"

#include <gtest/gtest.h>

namespace nextview::camera {
namespace {

TEST(CameraFrames, RightOpticalIsBaselineAlongTheLeftXAxisAsItsProjectionSays) {
  Calibration calibration;
  calibration.baseline_m = 0.12;
  const FrameTransform t = StereoTransform(calibration);
  EXPECT_EQ(t.parent, kLeftOpticalFrame);
  EXPECT_EQ(t.child, kRightOpticalFrame);
  EXPECT_LT((t.X_parent_child.translation() - Eigen::Vector3d(0.12, 0.0, 0.0)).norm(), 1e-15);
  EXPECT_TRUE(t.X_parent_child.linear().isIdentity(0.0));
  const Eigen::Matrix<double, 3, 4> P_right = ProjectionMatrix(calibration, true);
  EXPECT_DOUBLE_EQ(P_right(0, 3), -calibration.fx * calibration.baseline_m);  // ROS's Tx
  // A point in the left frame projects through the right P where the right camera, placed by
  // the transform, sees it.
  const Eigen::Vector3d p_left(0.05, -0.03, 0.8);
  const Eigen::Vector3d p_right = t.X_parent_child.inverse() * p_left;
  const Eigen::Vector3d via_p = P_right * p_left.homogeneous();
  const Eigen::Vector2d expected(calibration.fx * p_right.x() / p_right.z() + calibration.cx,
                                 calibration.fy * p_right.y() / p_right.z() + calibration.cy);
  EXPECT_LT((via_p.hnormalized() - expected).norm(), 1e-9);
  // The left P is K [I | 0]; the disparity is fx * baseline / z.
  const Eigen::Vector3d via_left = ProjectionMatrix(calibration, false) * p_left.homogeneous();
  EXPECT_NEAR(via_left.hnormalized().x() - via_p.hnormalized().x(), calibration.fx * 0.12 / 0.8, 1e-9);
}

TEST(CameraFrames, OnlyACameraThatMovesItselfPublishesItsPose) {
  const Eigen::Isometry3d X = Eigen::Translation3d(0.3, 0.2, 0.5) * Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY());
  const auto internal = PoseTransform("internal", "lab", X);
  ASSERT_TRUE(internal);
  EXPECT_EQ(internal->parent, "lab");
  EXPECT_EQ(internal->child, kLeftOpticalFrame);
  EXPECT_TRUE(internal->X_parent_child.isApprox(X, 1e-15));
  EXPECT_FALSE(PoseTransform("external", "lab", X));  // the robot's chain gives that edge
}

}  // namespace
}  // namespace nextview::camera
