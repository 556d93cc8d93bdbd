#include "components/camera/frames.hpp"

namespace nextview::camera {

FrameTransform StereoTransform(const Calibration& calibration) {
  FrameTransform t{kLeftOpticalFrame, kRightOpticalFrame, Eigen::Isometry3d::Identity()};
  t.X_parent_child.translation() = Eigen::Vector3d(calibration.baseline_m, 0.0, 0.0);
  return t;
}

Eigen::Matrix<double, 3, 4> ProjectionMatrix(const Calibration& calibration, bool right) {
  Eigen::Matrix3d K;
  K << calibration.fx, 0.0, calibration.cx, 0.0, calibration.fy, calibration.cy, 0.0, 0.0, 1.0;
  Eigen::Matrix<double, 3, 4> P;
  P.leftCols<3>() = K;
  // [I | t] with t the left frame's origin in the right frame.
  P.col(3) = K * Eigen::Vector3d(right ? -calibration.baseline_m : 0.0, 0.0, 0.0);
  return P;
}

std::optional<FrameTransform> PoseTransform(const std::string& motion, const std::string& world_frame,
                                            const Eigen::Isometry3d& X_world_left) {
  if (motion != "internal") return std::nullopt;
  return FrameTransform{world_frame, kLeftOpticalFrame, X_world_left};
}

}  // namespace nextview::camera
