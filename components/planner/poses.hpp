#pragma once
/// @file
/// Camera poses as the planner compares them: the same place, the movement cost between two,
/// the azimuth about the table.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>

#include "components/planner/planner_config.hpp"

namespace nextview::planner {

/// Two camera poses closer than this (m) and turned by less than kSamePlaceAngleRad are the
/// same place: the viewpoint the camera stands at, a view taken again. Well under a
/// viewpoint ring's spacing, well over a pose's round trip through a message.
inline constexpr double kSamePlaceDistanceM = 0.01;
inline constexpr double kSamePlaceAngleRad = 0.01;

/// Whether every entry of X is finite (a NaN pose is bad input, not a place).
[[nodiscard]] bool IsFinite(const Eigen::Isometry3d& X);

/// Whether a and b are the same place (kSamePlaceDistanceM, kSamePlaceAngleRad).
[[nodiscard]] bool SamePose(const Eigen::Isometry3d& X_world_a, const Eigen::Isometry3d& X_world_b);

/// Distance (m) from p to the segment a-b.
[[nodiscard]] double SegmentPointDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p);

/// Azimuth of a camera position about the table centre (world z), in [0, 2 pi).
[[nodiscard]] double Azimuth(const Eigen::Isometry3d& X_world_camera);

/// Movement cost between two camera poses (PlannerConfig::cost_per_rad / cost_per_m).
double MovementCost(const PlannerConfig& config, const Eigen::Isometry3d& X_world_from,
                    const Eigen::Isometry3d& X_world_to);

/// Movement cost of a plan's move to candidate `to` (at X_world_to) from candidate `from`
/// (nullopt: a pose at no candidate, X_world_from): (*travel_cost)(from, to) where there is a
/// matrix and a `from`, else MovementCost. @pre travel_cost, when given, covers both indices.
double TravelCost(const PlannerConfig& config, const Eigen::MatrixXd* travel_cost, std::optional<std::size_t> from,
                  const Eigen::Isometry3d& X_world_from, std::size_t to, const Eigen::Isometry3d& X_world_to);

}  // namespace nextview::planner
