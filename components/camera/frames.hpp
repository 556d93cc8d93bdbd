#pragma once
/// @file
/// The camera's tf frames, without DDS: the frame ids of its images and which transforms it
/// broadcasts. `/tf_static`: left optical -> right optical (stereo sources), in both motion
/// modes. `/tf`: world -> left optical with every pose, only with motion internal (the camera
/// knows where it is); with motion external the robot's chain ends in the left optical frame,
/// and a second parent would break the tree.

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "components/camera/source.hpp"

namespace nextview::camera {

/// frame_id of the left and right images and camera_info (optical frames: x right, y down,
/// z forward).
inline constexpr char kLeftOpticalFrame[] = "camera_left_optical";
inline constexpr char kRightOpticalFrame[] = "camera_right_optical";

/// One tf edge: the child frame's pose in the parent frame.
struct FrameTransform {
  std::string parent;
  std::string child;
  Eigen::Isometry3d X_parent_child{Eigen::Isometry3d::Identity()};
};

/// left optical -> right optical: the right camera baseline_m along the left one's x axis,
/// the same orientation (rectified), so a point at x in the left frame is at x - baseline_m in
/// the right one, as ProjectionMatrix's right P (P[3] = -fx * baseline_m) has it.
FrameTransform StereoTransform(const Calibration& calibration);

/// The CameraInfo P of the left (K [I | 0]) or the right camera (K [I | t] with t = (-baseline_m,
/// 0, 0): ROS's Tx = -fx * baseline), both in rectified coordinates.
Eigen::Matrix<double, 3, 4> ProjectionMatrix(const Calibration& calibration, bool right);

/// world -> left optical at `X_world_left` when the camera moves itself (`motion` "internal");
/// nullopt for "external" (the robot provides that edge).
std::optional<FrameTransform> PoseTransform(const std::string& motion, const std::string& world_frame,
                                            const Eigen::Isometry3d& X_world_left);

}  // namespace nextview::camera
