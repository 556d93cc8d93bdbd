// The only file that sees ROS 1 types. ROS 1's message headers use std::allocator<void>::rebind,
// which C++20 removed, so this file is compiled as C++17 (common/transform/CMakeLists.txt).
#include "common/transform/transform_buffer.hpp"

#include <console_bridge/console.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "common/estimation/errors.hpp"
#include "common/log/log.hpp"

namespace nextview::transform {
namespace {

using estimation::InvalidInput;
using estimation::InvalidInputKind;

constexpr std::int64_t kNsPerS = 1'000'000'000;
/// ros::Time holds unsigned 32-bit seconds.
constexpr std::int64_t kMaxStampNs = static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max()) * kNsPerS;
constexpr double kRotationTolerance = 1e-3;
/// tf2 wants an authority per transform for its diagnostics; the buffer has one source.
constexpr const char* kAuthority = "nextview";

/// tf2 reports ignored (repeated or too old) data through console_bridge, which writes to
/// stderr for every sample; route it to our log at debug level (Add() returns false for it,
/// so callers count it). Errors stay warnings: our checks run first, so they mean a bug.
class LogHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      log::Get("tf2")->warn("{}", text);
    else
      log::Get("tf2")->debug("{}", text);
  }
};

void RouteTf2Logging() {
  static LogHandler handler;
  static std::once_flag once;
  std::call_once(once, [] { console_bridge::useOutputHandler(&handler); });
}

ros::Time ToRosTime(std::int64_t stamp_ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(stamp_ns));
  return t;
}

std::int64_t ToNs(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

std::string StripSlash(const std::string& frame) { return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame; }

[[noreturn]] void Fail(InvalidInputKind kind, const std::string& field, const std::string& what) {
  throw InvalidInput(kind, field + ": " + what);
}

void CheckFrames(const std::string& parent, const std::string& child, const std::string& field) {
  // tf2 drops one leading '/' (ROS 1 names), so "/world" and "world" are one frame.
  if (StripSlash(parent).empty())
    Fail(InvalidInputKind::kInvalidArgument, field + ".header.frame_id", "empty frame name");
  if (StripSlash(child).empty())
    Fail(InvalidInputKind::kInvalidArgument, field + ".child_frame_id", "empty frame name");
  if (StripSlash(parent) == StripSlash(child))
    Fail(InvalidInputKind::kInvalidArgument, field + ".child_frame_id", "\"" + child + "\" is its own parent");
}

/// The rotation of X as a unit quaternion. @throws InvalidInput unless X's linear part is a
/// rotation within kRotationTolerance.
Eigen::Quaterniond RotationOf(const Eigen::Isometry3d& X, const std::string& field) {
  if (!X.matrix().allFinite()) Fail(InvalidInputKind::kNonFinite, field + ".transform", "NaN or infinite value");
  const Eigen::Matrix3d R = X.linear();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kRotationTolerance || R.determinant() < 0.0)
    Fail(InvalidInputKind::kInvalidArgument, field + ".transform.rotation",
         "not a rotation (|R^T R - I| = " + std::to_string(off) + ", det " + std::to_string(R.determinant()) + ")");
  // The nearest rotation (polar decomposition): a quaternion read off R directly would carry
  // R's error into the result.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Eigen::Quaterniond(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose())).normalized();
}

geometry_msgs::TransformStamped ToRos(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                                      const Eigen::Isometry3d& X, const Eigen::Quaterniond& q) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp = ToRosTime(stamp_ns);
  t.child_frame_id = child;
  t.transform.translation.x = X.translation().x();
  t.transform.translation.y = X.translation().y();
  t.transform.translation.z = X.translation().z();
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  return t;
}

Eigen::Isometry3d FromRos(const geometry_msgs::Transform& t) {
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return X;
}

void SetWhy(std::string* why, const std::string& text) {
  if (why) *why = text;
}

}  // namespace

struct TransformBuffer::Impl {
  explicit Impl(double cache_s) : buffer(ros::Duration(cache_s)) {}

  /// Unknown frames are named here: tf2 returns identity for target == source even when it
  /// has never heard of the frame.
  bool FramesExist(const std::string& target, const std::string& source, std::string* why) const {
    for (const auto& [role, frame] : {std::pair{"target", &target}, std::pair{"source", &source}}) {
      if (!buffer._frameExists(StripSlash(*frame))) {
        SetWhy(why, std::string(role) + " frame \"" + *frame + "\" does not exist (no transform names it)");
        return false;
      }
    }
    return true;
  }

  std::optional<geometry_msgs::TransformStamped> Get(const std::string& target, const std::string& source,
                                                     const ros::Time& time, std::string* why) const {
    try {
      return buffer.lookupTransform(target, source, time);
    } catch (const tf2::TransformException& e) {
      SetWhy(why, e.what());
      return std::nullopt;
    }
  }

  /// The data time nearest stamp_ns within tolerance_ns, when stamp_ns lies outside the
  /// chain's data (tf2 has no query for a chain's oldest common time: canTransform is true
  /// exactly on [oldest, newest], so a bisection finds the oldest).
  std::optional<std::int64_t> NearestDataTime(const std::string& target, const std::string& source,
                                              std::int64_t stamp_ns, std::int64_t tolerance_ns) const {
    const auto latest = Get(target, source, ros::Time(0), nullptr);
    if (!latest) return std::nullopt;
    const std::int64_t newest_ns = ToNs(latest->header.stamp);
    if (stamp_ns > newest_ns) {
      if (stamp_ns - newest_ns <= tolerance_ns) return newest_ns;
      return std::nullopt;
    }
    std::int64_t hi = stamp_ns + std::min(tolerance_ns, newest_ns - stamp_ns);
    if (!buffer.canTransform(target, source, ToRosTime(hi))) return std::nullopt;
    std::int64_t lo = stamp_ns;  // canTransform(lo) is false: the lookup at stamp_ns failed
    while (hi - lo > 1) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (buffer.canTransform(target, source, ToRosTime(mid)) ? hi : lo) = mid;
    }
    return hi;
  }

  tf2::BufferCore buffer;
};

TransformBuffer::TransformBuffer(double cache_s) {
  if (!std::isfinite(cache_s) || cache_s <= 0.0)
    throw std::invalid_argument("cache_s: " + std::to_string(cache_s) + " is not a positive number of seconds");
  RouteTf2Logging();
  impl_ = std::make_unique<Impl>(cache_s);
}

TransformBuffer::~TransformBuffer() = default;

bool TransformBuffer::Add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
                          const Eigen::Isometry3d& X_parent_child, bool is_static, const std::string& field) {
  CheckFrames(parent, child, field);
  if (!is_static && (stamp_ns <= 0 || stamp_ns > kMaxStampNs))
    Fail(InvalidInputKind::kInvalidArgument, field + ".header.stamp",
         std::to_string(stamp_ns) + " ns is not a positive stamp before 2106");
  const Eigen::Quaterniond q = RotationOf(X_parent_child, field);
  return impl_->buffer.setTransform(ToRos(parent, child, is_static ? 0 : stamp_ns, X_parent_child, q), kAuthority,
                                    is_static);
}

std::optional<Eigen::Isometry3d> TransformBuffer::Lookup(const std::string& target, const std::string& source,
                                                         std::int64_t stamp_ns, std::int64_t tolerance_ns,
                                                         std::string* why) const {
  if (tolerance_ns < 0) throw std::invalid_argument("tolerance_ns: " + std::to_string(tolerance_ns) + " is negative");
  if (stamp_ns <= 0 || stamp_ns > kMaxStampNs) {
    SetWhy(why, "stamp " + std::to_string(stamp_ns) + " ns is not a positive stamp before 2106");
    return std::nullopt;
  }
  if (!impl_->FramesExist(target, source, why)) return std::nullopt;
  std::string exact_why;
  if (auto t = impl_->Get(target, source, ToRosTime(stamp_ns), &exact_why)) return FromRos(t->transform);
  // Only a stamp outside the data can be helped by the tolerance; tf2 says which it was.
  const auto nearest_ns = impl_->NearestDataTime(target, source, stamp_ns, tolerance_ns);
  if (nearest_ns) {
    if (auto t = impl_->Get(target, source, ToRosTime(*nearest_ns), nullptr)) return FromRos(t->transform);
  }
  SetWhy(why, exact_why);
  return std::nullopt;
}

std::optional<Eigen::Isometry3d> TransformBuffer::LookupLatest(const std::string& target, const std::string& source,
                                                               std::string* why, std::int64_t* stamp_ns) const {
  if (!impl_->FramesExist(target, source, why)) return std::nullopt;
  const auto t = impl_->Get(target, source, ros::Time(0), why);
  if (!t) return std::nullopt;
  if (stamp_ns) *stamp_ns = ToNs(t->header.stamp);
  return FromRos(t->transform);
}

void TransformBuffer::Clear() { impl_->buffer.clear(); }

}  // namespace nextview::transform
