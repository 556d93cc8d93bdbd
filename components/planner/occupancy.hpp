#pragma once
/// @file
/// What the planner asks of an occupancy map (the scene model's OctoMap), as an interface so
/// the planner's core does not depend on OctoMap: occlusion of a sight line by occupied
/// space, and unknown space for the exploration term.

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace nextview::planner {

/// Read-only occupancy queries in the world frame.
/// Thread-safety: implementations must allow concurrent const calls (the planner's workers
/// query one map at once; OctoMap documents castRay/search as safe for that).
class OccupancyMap {
 public:
  virtual ~OccupancyMap() = default;
  /// True when the segment from -> to passes through an occupied cell.
  [[nodiscard]] virtual bool SegmentOccupied(const Eigen::Vector3d& from_world,
                                             const Eigen::Vector3d& to_world) const = 0;
  /// True when the cell holding the point was never observed.
  [[nodiscard]] virtual bool Unknown(const Eigen::Vector3d& p_world) const = 0;
  /// True when the cell holding the point was observed free.
  [[nodiscard]] virtual bool Free(const Eigen::Vector3d& p_world) const = 0;

  /// Along from -> to: how far (m) the segment runs through observed free space before its
  /// first occupied or unknown cell (the whole length when there is none), and which it was.
  struct SightLine {
    double free_m{0.0};
    bool occupied{false};
  };
  [[nodiscard]] virtual SightLine FirstNonFree(const Eigen::Vector3d& from_world,
                                               const Eigen::Vector3d& to_world) const = 0;
  /// Centres of the occupied cells in the box [min_world, max_world]: the surfaces seen.
  [[nodiscard]] virtual std::vector<Eigen::Vector3d> OccupiedCells(const Eigen::Vector3d& min_world,
                                                                   const Eigen::Vector3d& max_world) const = 0;
};

/// An OccupancyMap from two point predicates (tests; simple maps): segments are marched at
/// `step_m`. Either predicate may be empty (nothing occupied / nothing unknown).
class PointOccupancyMap final : public OccupancyMap {
 public:
  using Predicate = std::function<bool(const Eigen::Vector3d&)>;
  /// @pre step_m > 0.
  PointOccupancyMap(Predicate occupied, Predicate unknown, double step_m);
  [[nodiscard]] bool SegmentOccupied(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const override;
  [[nodiscard]] bool Unknown(const Eigen::Vector3d& p_world) const override;
  [[nodiscard]] bool Free(const Eigen::Vector3d& p_world) const override;
  [[nodiscard]] SightLine FirstNonFree(const Eigen::Vector3d& from_world,
                                       const Eigen::Vector3d& to_world) const override;
  /// The points of a step_m grid from min_world where `occupied` holds.
  [[nodiscard]] std::vector<Eigen::Vector3d> OccupiedCells(const Eigen::Vector3d& min_world,
                                                           const Eigen::Vector3d& max_world) const override;

 private:
  Predicate occupied_;
  Predicate unknown_;
  double step_m_;
};

}  // namespace nextview::planner
