#include "common/convert/msg_convert.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "common/estimation/entropy.hpp"

namespace nextview::convert {
namespace {

using estimation::InvalidInput;
using estimation::InvalidInputKind;

[[noreturn]] void Fail(InvalidInputKind kind, const std::string& field, const std::string& what) {
  throw InvalidInput(kind, field + ": " + what);
}

/// Runs a check of the estimation core and prefixes its message with the field.
template <class F>
void Prefixed(const std::string& field, F&& check) {
  try {
    check();
  } catch (const InvalidInput& e) {
    Fail(e.kind(), field, e.what());
  }
}

}  // namespace

namespace {

/// A point and a (w, x, y, z) quaternion as an isometry; refuses a non-finite value (`field`)
/// and a quaternion whose norm is off 1 by more than `norm_tolerance` (`rotation_field`),
/// then normalises it.
Eigen::Isometry3d IsometryFrom(double x, double y, double z, Eigen::Quaterniond q, double norm_tolerance,
                               const std::string& field, const std::string& rotation_field) {
  for (double v : {x, y, z, q.w(), q.x(), q.y(), q.z()}) {
    if (!std::isfinite(v)) Fail(InvalidInputKind::kNonFinite, field, "NaN or infinite value");
  }
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > norm_tolerance) {
    Fail(InvalidInputKind::kInvalidArgument, rotation_field, "quaternion norm " + std::to_string(norm) + " is not 1");
  }
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

/// Writes X's translation and rotation into a message's point-like and quaternion fields.
template <class Point, class Quaternion>
void SetFrom(const Eigen::Isometry3d& X, Point& point, Quaternion& rotation) {
  const Eigen::Quaterniond q(X.rotation());
  point.x(X.translation().x());
  point.y(X.translation().y());
  point.z(X.translation().z());
  rotation.w(q.w());
  rotation.x(q.x());
  rotation.y(q.y());
  rotation.z(q.z());
}

}  // namespace

geometry_msgs::msg::Pose ToPoseMsg(const Eigen::Isometry3d& X) {
  geometry_msgs::msg::Pose pose;
  SetFrom(X, pose.position(), pose.orientation());
  return pose;
}

Eigen::Isometry3d FromPoseMsg(const geometry_msgs::msg::Pose& pose, const std::string& field) {
  const auto& p = pose.position();
  const auto& o = pose.orientation();
  // A pose's quaternion passes within 0.1 (then normalised): peers round differently.
  return IsometryFrom(p.x(), p.y(), p.z(), Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()), 0.1, field,
                      field + ".orientation");
}

geometry_msgs::msg::Transform ToTransformMsg(const Eigen::Isometry3d& X) {
  geometry_msgs::msg::Transform msg;
  SetFrom(X, msg.translation(), msg.rotation());
  return msg;
}

geometry_msgs::msg::TransformStamped ToTransformStampedMsg(const Eigen::Isometry3d& X_parent_child,
                                                           const std::string& parent, const std::string& child,
                                                           const builtin_interfaces::msg::Time& stamp) {
  geometry_msgs::msg::TransformStamped msg;
  msg.header().stamp(stamp);
  msg.header().frame_id(parent);
  msg.child_frame_id(child);
  msg.transform() = ToTransformMsg(X_parent_child);
  return msg;
}

Eigen::Isometry3d FromTransformMsg(const geometry_msgs::msg::Transform& msg, const std::string& field) {
  const auto& p = msg.translation();
  const auto& o = msg.rotation();
  return IsometryFrom(p.x(), p.y(), p.z(), Eigen::Quaterniond(o.w(), o.x(), o.y(), o.z()), kTransformNormTolerance,
                      field, field + ".rotation");
}

nextview_msgs::msg::PoseGaussian ToPoseGaussianMsg(const estimation::MixtureComponent& component) {
  nextview_msgs::msg::PoseGaussian msg;
  msg.class_id(component.class_id);
  msg.weight(component.weight);
  for (int i = 0; i < 6; ++i) msg.mean()[static_cast<std::size_t>(i)] = component.gaussian.mean(i);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c)
      msg.covariance()[static_cast<std::size_t>(r * 6 + c)] = component.gaussian.covariance(r, c);
  }
  return msg;
}

estimation::MixtureComponent FromPoseGaussianMsg(const nextview_msgs::msg::PoseGaussian& msg,
                                                 const std::string& field) {
  estimation::MixtureComponent component;
  component.class_id = msg.class_id();
  component.weight = msg.weight();
  if (!std::isfinite(component.weight)) Fail(InvalidInputKind::kNonFinite, field + ".weight", "NaN or infinite");
  if (component.weight < 0.0) Fail(InvalidInputKind::kNegativeWeight, field + ".weight", "negative");
  for (int i = 0; i < 6; ++i) component.gaussian.mean(i) = msg.mean()[static_cast<std::size_t>(i)];
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c)
      component.gaussian.covariance(r, c) = msg.covariance()[static_cast<std::size_t>(r * 6 + c)];
  }
  Prefixed(field, [&] { estimation::Validate(component.gaussian); });
  return component;
}

std::vector<nextview_msgs::msg::ClassProbability> ClassesToMsg(const estimation::GaussianMixture& mixture) {
  std::vector<nextview_msgs::msg::ClassProbability> out;
  for (const auto& c : estimation::ClassHistogram(mixture)) {
    nextview_msgs::msg::ClassProbability p;
    p.class_id(c.class_id);
    p.probability(static_cast<float>(c.probability));
    out.push_back(p);
  }
  return out;
}

namespace {

estimation::GaussianMixture MixtureFromMsg(const std::vector<nextview_msgs::msg::PoseGaussian>& components,
                                           const std::vector<nextview_msgs::msg::ClassProbability>& classes,
                                           const std::string& field) {
  if (components.empty()) Fail(InvalidInputKind::kEmptyMixture, field + ".components", "empty");
  estimation::GaussianMixture mixture;
  mixture.components.reserve(components.size());
  double weight_sum = 0.0;
  std::map<estimation::ClassId, double> class_mass;
  for (std::size_t i = 0; i < components.size(); ++i) {
    mixture.components.push_back(FromPoseGaussianMsg(components[i], field + ".components[" + std::to_string(i) + "]"));
    weight_sum += mixture.components.back().weight;
    class_mass[mixture.components.back().class_id] += mixture.components.back().weight;
  }
  if (std::abs(weight_sum - 1.0) > estimation::kWeightSumTolerance * 100) {
    Fail(InvalidInputKind::kWeightsNotNormalized, field + ".components",
         "weights sum to " + std::to_string(weight_sum) + ", not 1");
  }
  // Tiny float drift from the sender is normalised away here, so the core sees exact sums.
  for (auto& c : mixture.components) c.weight /= weight_sum;

  if (classes.empty()) Fail(InvalidInputKind::kEmptyMixture, field + ".classes", "empty");
  double class_sum = 0.0;
  std::set<estimation::ClassId> seen;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const std::string f = field + ".classes[" + std::to_string(i) + "]";
    const double p = classes[i].probability();
    if (!std::isfinite(p)) Fail(InvalidInputKind::kNonFinite, f, "probability is NaN or infinite");
    if (p < 0.0) Fail(InvalidInputKind::kNegativeWeight, f, "probability is negative");
    if (!seen.insert(classes[i].class_id()).second) {
      Fail(InvalidInputKind::kInvalidArgument, f, "class " + std::to_string(classes[i].class_id()) + " listed twice");
    }
    class_sum += p;
  }
  if (std::abs(class_sum - 1.0) > kClassSumTolerance) {
    Fail(InvalidInputKind::kWeightsNotNormalized, field + ".classes",
         "probabilities sum to " + std::to_string(class_sum) + ", not 1");
  }
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const auto it = class_mass.find(classes[i].class_id());
    const double mass = it == class_mass.end() ? 0.0 : it->second / weight_sum;
    if (std::abs(mass - classes[i].probability()) > kClassSumTolerance) {
      Fail(InvalidInputKind::kIncompatible, field + ".classes[" + std::to_string(i) + "]",
           "probability " + std::to_string(classes[i].probability()) + " of class " +
               std::to_string(classes[i].class_id()) + " disagrees with its components' weight " +
               std::to_string(mass));
    }
  }
  for (const auto& [class_id, mass] : class_mass) {
    if (!seen.count(class_id) && mass / weight_sum > kClassSumTolerance) {
      Fail(InvalidInputKind::kIncompatible, field + ".classes",
           "class " + std::to_string(class_id) + " has components but is not listed");
    }
  }
  return mixture;
}

}  // namespace

nextview_msgs::msg::Detection ToDetectionMsg(const estimation::Detection& detection, std::uint32_t matched_features,
                                             std::uint32_t expected_features) {
  nextview_msgs::msg::Detection msg;
  msg.classes(ClassesToMsg(detection.likelihood));
  for (const auto& c : detection.likelihood.components) msg.components().push_back(ToPoseGaussianMsg(c));
  msg.matched_features(matched_features);
  msg.expected_features(expected_features);
  return msg;
}

estimation::Detection FromDetectionMsg(const nextview_msgs::msg::Detection& msg, const std::string& field) {
  estimation::Detection detection;
  detection.likelihood = MixtureFromMsg(msg.components(), msg.classes(), field);
  return detection;
}

nextview_msgs::msg::ObjectHypothesis ToHypothesisMsg(const estimation::ObjectHypothesis& hypothesis,
                                                     const estimation::EstimationConfig& config) {
  nextview_msgs::msg::ObjectHypothesis msg;
  msg.instance_id(hypothesis.instance_id);
  msg.classes(ClassesToMsg(hypothesis.belief));
  for (const auto& c : hypothesis.belief.components) msg.components().push_back(ToPoseGaussianMsg(c));
  msg.entropy_upper_bound(estimation::EntropyUpperBound(hypothesis.belief));
  msg.satisfied(estimation::IsSatisfied(hypothesis, config));
  msg.observations(hypothesis.observations);
  return msg;
}

estimation::ObjectHypothesis FromHypothesisMsg(const nextview_msgs::msg::ObjectHypothesis& msg,
                                               const std::string& field) {
  estimation::ObjectHypothesis hypothesis;
  hypothesis.instance_id = msg.instance_id();
  if (hypothesis.instance_id == 0) Fail(InvalidInputKind::kInvalidArgument, field + ".instance_id", "0 is not an id");
  hypothesis.belief = MixtureFromMsg(msg.components(), msg.classes(), field);
  hypothesis.observations = msg.observations();
  return hypothesis;
}

void ToSceneModelMsg(const estimation::Scene& scene, const estimation::EstimationConfig& config,
                     nextview_msgs::msg::SceneModel& out) {
  out.objects().clear();
  out.objects().reserve(scene.objects.size());
  double total = 0.0;
  bool all = !scene.objects.empty();
  for (const auto& object : scene.objects) {
    out.objects().push_back(ToHypothesisMsg(object, config));
    total += out.objects().back().entropy_upper_bound();
    all = all && out.objects().back().satisfied();
  }
  out.total_entropy(total);
  out.all_satisfied(all);
}

estimation::Scene FromSceneModelMsg(const nextview_msgs::msg::SceneModel& msg) {
  estimation::Scene scene;
  std::set<estimation::InstanceId> ids;
  for (std::size_t i = 0; i < msg.objects().size(); ++i) {
    const std::string field = "objects[" + std::to_string(i) + "]";
    scene.objects.push_back(FromHypothesisMsg(msg.objects()[i], field));
    const auto id = scene.objects.back().instance_id;
    if (!ids.insert(id).second) {
      Fail(InvalidInputKind::kInvalidArgument, field + ".instance_id", "instance " + std::to_string(id) + " twice");
    }
    scene.next_instance_id = std::max(scene.next_instance_id, id + 1);
  }
  return scene;
}

builtin_interfaces::msg::Time ToTimeMsg(std::chrono::system_clock::time_point t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  builtin_interfaces::msg::Time msg;
  msg.sec(static_cast<std::int32_t>(ns / 1000000000));
  msg.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return msg;
}

builtin_interfaces::msg::Time NowMsg() { return ToTimeMsg(std::chrono::system_clock::now()); }

std::int64_t ToNanoseconds(const builtin_interfaces::msg::Time& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 + static_cast<std::int64_t>(t.nanosec());
}

double ToSeconds(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }

}  // namespace nextview::convert
