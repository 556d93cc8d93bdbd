#include "components/camera/arrival.hpp"

namespace nextview::camera {

std::pair<double, double> PoseDifference(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b) {
  const double distance_m = (X_world_a.translation() - X_world_b.translation()).norm();
  const double angle_rad = Eigen::AngleAxisd(X_world_a.rotation().transpose() * X_world_b.rotation()).angle();
  return {distance_m, angle_rad};
}

void ArrivalMonitor::AddPose(const Eigen::Isometry3d& X_world_camera, std::int64_t stamp_ns) {
  if (newest_ && stamp_ns < newest_stamp_ns_) return;
  newest_ = X_world_camera;
  newest_stamp_ns_ = stamp_ns;
  // Still means: every pose since rest_since_ is within still_m / still_rad of the first one.
  const auto [moved_m, turned_rad] = PoseDifference(rest_pose_, X_world_camera);
  if (rest_since_ns_ == 0 || moved_m > config_.still_m || turned_rad > config_.still_rad) {
    rest_pose_ = X_world_camera;
    rest_since_ns_ = stamp_ns;
  }
}

std::optional<std::pair<double, double>> ArrivalMonitor::DistanceToGoal() const {
  if (!goal_ || !newest_) return std::nullopt;
  return PoseDifference(*goal_, *newest_);
}

bool ArrivalMonitor::Arrived() const {
  const auto distance = DistanceToGoal();
  if (!distance) return false;
  if (distance->first > config_.tolerance_m || distance->second > config_.tolerance_rad) return false;
  return static_cast<double>(newest_stamp_ns_ - rest_since_ns_) * 1e-9 >= config_.settle_s;
}

}  // namespace nextview::camera
