#include "components/planner/poses.hpp"

#include <algorithm>
#include <cmath>

#include "common/estimation/pose.hpp"

namespace nextview::planner {

bool IsFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

bool SamePose(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b) {
  const Eigen::AngleAxisd turn(X_world_a.linear().transpose() * X_world_b.linear());
  return (X_world_a.translation() - X_world_b.translation()).norm() < kSamePlaceDistanceM &&
         std::abs(turn.angle()) < kSamePlaceAngleRad;
}

double SegmentPointDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double Azimuth(const Eigen::Isometry3d& X_world_camera) {
  double a = std::atan2(X_world_camera.translation().y(), X_world_camera.translation().x());
  if (a < 0) a += estimation::kTwoPi;
  return a;
}

double MovementCost(const PlannerConfig& config, const Eigen::Isometry3d& X_world_from,
                    const Eigen::Isometry3d& X_world_to) {
  const Eigen::AngleAxisd turn(X_world_from.linear().transpose() * X_world_to.linear());
  const double distance_m = (X_world_to.translation() - X_world_from.translation()).norm();
  return config.cost_per_rad * std::abs(turn.angle()) + config.cost_per_m * distance_m;
}

double TravelCost(const PlannerConfig& config, const Eigen::MatrixXd* travel_cost, std::optional<std::size_t> from,
                  const Eigen::Isometry3d& X_world_from, std::size_t to, const Eigen::Isometry3d& X_world_to) {
  if (travel_cost && from) return (*travel_cost)(static_cast<Eigen::Index>(*from), static_cast<Eigen::Index>(to));
  return MovementCost(config, X_world_from, X_world_to);
}

}  // namespace nextview::planner
