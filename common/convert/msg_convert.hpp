#pragma once
/// @file
/// Conversions between the topic types (idl/) and the estimation core's values. The decoding
/// direction validates everything a sample from the network could get wrong and throws
/// estimation::InvalidInput whose message names the field, e.g.
/// "detections[2].components[0].covariance: not positive definite", so a node can reject
/// exactly that part, count it by kind() and run on.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <string>

#include "builtin_interfaces/msg/Time.h"
#include "common/estimation/config.hpp"
#include "common/estimation/errors.hpp"
#include "common/estimation/hypothesis.hpp"
#include "common/estimation/scene.hpp"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/Transform.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nextview_msgs/msg/Detection.h"
#include "nextview_msgs/msg/ObjectHypothesis.h"
#include "nextview_msgs/msg/PoseGaussian.h"
#include "nextview_msgs/msg/SceneModel.h"

namespace nextview::convert {

/// Largest deviation of sum(ClassProbability.probability) from 1 that is accepted
/// (probabilities travel as float32).
inline constexpr double kClassSumTolerance = 1e-3;

geometry_msgs::msg::Pose ToPoseMsg(const Eigen::Isometry3d& X);
/// The quaternion is normalised when its norm is within [0.9, 1.1] (float round trips),
/// rejected otherwise. @throws estimation::InvalidInput (kNonFinite, kInvalidArgument).
Eigen::Isometry3d FromPoseMsg(const geometry_msgs::msg::Pose& pose, const std::string& field = "pose");

/// Largest deviation of a transform's quaternion norm from 1 that is accepted (tf2's own
/// tolerance: transforms travel as float64, so more is a broken sender, not rounding).
inline constexpr double kTransformNormTolerance = 1e-3;

geometry_msgs::msg::Transform ToTransformMsg(const Eigen::Isometry3d& X);
/// The quaternion is normalised when its norm is within kTransformNormTolerance of 1, rejected
/// otherwise. @throws estimation::InvalidInput (kNonFinite, kInvalidArgument) naming `field`.
Eigen::Isometry3d FromTransformMsg(const geometry_msgs::msg::Transform& msg, const std::string& field = "transform");
/// One tf edge: `X_parent_child` (the child frame's pose in the parent frame) as a
/// TransformStamped with header.frame_id = parent and child_frame_id = child.
geometry_msgs::msg::TransformStamped ToTransformStampedMsg(const Eigen::Isometry3d& X_parent_child,
                                                           const std::string& parent, const std::string& child,
                                                           const builtin_interfaces::msg::Time& stamp);

nextview_msgs::msg::PoseGaussian ToPoseGaussianMsg(const estimation::MixtureComponent& component);
/// Component checks of estimation::Validate(Gaussian6) with the field in the message.
estimation::MixtureComponent FromPoseGaussianMsg(const nextview_msgs::msg::PoseGaussian& msg, const std::string& field);

/// Class histogram of a mixture as messages.
std::vector<nextview_msgs::msg::ClassProbability> ClassesToMsg(const estimation::GaussianMixture& mixture);

nextview_msgs::msg::Detection ToDetectionMsg(const estimation::Detection& detection, std::uint32_t matched_features,
                                             std::uint32_t expected_features);
/// Validates: components present, finite, symmetric positive-definite covariances, weights
/// >= 0 summing to one, classes summing to one and agreeing with the components' class mass
/// (kClassSumTolerance), no class listed twice. Class ids are not checked against a database
/// (the caller knows its classes).
estimation::Detection FromDetectionMsg(const nextview_msgs::msg::Detection& msg,
                                       const std::string& field = "detection");

nextview_msgs::msg::ObjectHypothesis ToHypothesisMsg(const estimation::ObjectHypothesis& hypothesis,
                                                     const estimation::EstimationConfig& config);
estimation::ObjectHypothesis FromHypothesisMsg(const nextview_msgs::msg::ObjectHypothesis& msg,
                                               const std::string& field = "object");

/// Fills objects, total_entropy and all_satisfied (all_satisfied is false for an empty
/// scene: nothing has been found yet). Header and sequence numbers are the caller's.
void ToSceneModelMsg(const estimation::Scene& scene, const estimation::EstimationConfig& config,
                     nextview_msgs::msg::SceneModel& out);
/// next_instance_id = 1 + the largest instance id. @throws estimation::InvalidInput naming
/// "objects[i]...", also for two objects with one instance id.
estimation::Scene FromSceneModelMsg(const nextview_msgs::msg::SceneModel& msg);

builtin_interfaces::msg::Time ToTimeMsg(std::chrono::system_clock::time_point t);
builtin_interfaces::msg::Time NowMsg();
/// Seconds since the epoch; for comparisons of stamps.
double ToSeconds(const builtin_interfaces::msg::Time& t);
/// The stamp as nanoseconds since the epoch (exact: a key for matching stamps).
std::int64_t ToNanoseconds(const builtin_interfaces::msg::Time& t);

}  // namespace nextview::convert
