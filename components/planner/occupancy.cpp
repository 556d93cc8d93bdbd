#include "components/planner/occupancy.hpp"

#include <cmath>
#include <cstdlib>

namespace nextview::planner {

PointOccupancyMap::PointOccupancyMap(Predicate occupied, Predicate unknown, double step_m)
    : occupied_(std::move(occupied)), unknown_(std::move(unknown)), step_m_(step_m) {
  if (!(step_m_ > 0.0)) std::abort();
}

bool PointOccupancyMap::SegmentOccupied(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const {
  if (!occupied_) return false;
  const Eigen::Vector3d d = to_world - from_world;
  const double length = d.norm();
  const int steps = static_cast<int>(std::ceil(length / step_m_));
  for (int i = 0; i <= steps; ++i) {
    const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    if (occupied_(from_world + t * d)) return true;
  }
  return false;
}

OccupancyMap::SightLine PointOccupancyMap::FirstNonFree(const Eigen::Vector3d& from_world,
                                                        const Eigen::Vector3d& to_world) const {
  const Eigen::Vector3d d = to_world - from_world;
  const double length = d.norm();
  const int steps = static_cast<int>(std::ceil(length / step_m_));
  for (int i = 0; i <= steps; ++i) {
    const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    const Eigen::Vector3d p = from_world + t * d;
    if (occupied_ && occupied_(p)) return {t * length, true};
    if (unknown_ && unknown_(p)) return {t * length, false};
  }
  return {length, false};
}

bool PointOccupancyMap::Unknown(const Eigen::Vector3d& p_world) const { return unknown_ && unknown_(p_world); }

}  // namespace nextview::planner
