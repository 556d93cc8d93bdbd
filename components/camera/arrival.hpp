#pragma once
/// @file
/// When a camera that a robot carries has arrived at its goal: the measured pose is within
/// tolerance of the goal and has stayed still for a settle time (images taken while the arm
/// still swings are blurred and posed wrong). No DDS here: the camera node feeds it poses.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "common/config/config.hpp"

namespace nextview::camera {

struct ArrivalConfig {
  /// The measured pose is this close to the goal (m, rad)...
  double tolerance_m{0.05};
  double tolerance_rad{0.1};
  /// ...and has moved less than still_m / still_rad for settle_s.
  double settle_s{0.3};
  double still_m{0.002};
  double still_rad{0.005};

  template <class V>
  void Visit(V& v) {
    using config::Range;
    v("tolerance_m", tolerance_m, "external motion: the measured pose is this close to the goal (m)",
      Range<double>{0.0, 10.0});
    v("tolerance_rad", tolerance_rad, "external motion: the measured orientation is this close to the goal's (rad)",
      Range<double>{0.0, 3.1416});
    v("settle_s", settle_s, "external motion: and has been still this long before a capture (s)",
      Range<double>{0.0, 60.0});
    v("still_m", still_m, "external motion: still means moving less than this (m) ...", Range<double>{0.0, 1.0});
    v("still_rad", still_rad, "external motion: ... and turning less than this (rad) over settle_s",
      Range<double>{0.0, 3.1416});
  }
};

/// Watches measured poses against one goal at a time.
class ArrivalMonitor {
 public:
  explicit ArrivalMonitor(const ArrivalConfig& config) : config_(config) {}

  /// A new goal (left optical frame in the world frame); forgets any previous one.
  void SetGoal(const Eigen::Isometry3d& X_world_goal) { goal_ = X_world_goal; }
  void ClearGoal() { goal_.reset(); }
  [[nodiscard]] bool has_goal() const { return goal_.has_value(); }

  /// A measured pose at stamp_ns (stamps increasing; an older one is ignored).
  void AddPose(const Eigen::Isometry3d& X_world_camera, std::int64_t stamp_ns);

  /// The goal is reached: within tolerance and still for settle_s up to the newest pose.
  [[nodiscard]] bool Arrived() const;

  /// Distance (m) and angle (rad) from the newest pose to the goal; nullopt without both.
  [[nodiscard]] std::optional<std::pair<double, double>> DistanceToGoal() const;

 private:
  ArrivalConfig config_;
  std::optional<Eigen::Isometry3d> goal_;
  std::optional<Eigen::Isometry3d> newest_;
  std::int64_t newest_stamp_ns_{0};
  /// Where the camera came to rest, and since when (the first pose of the still stretch).
  Eigen::Isometry3d rest_pose_{Eigen::Isometry3d::Identity()};
  std::int64_t rest_since_ns_{0};
};

/// Position distance (m) and rotation angle (rad) between two poses.
std::pair<double, double> PoseDifference(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b);

}  // namespace nextview::camera
