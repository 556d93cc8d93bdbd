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

std::vector<Eigen::Vector3d> PointOccupancyMap::OccupiedCells(const Eigen::Vector3d& min_world,
                                                              const Eigen::Vector3d& max_world) const {
  std::vector<Eigen::Vector3d> cells;
  if (!occupied_) return cells;
  const Eigen::Vector3d extent = max_world - min_world;
  if ((extent.array() < 0.0).any()) return cells;
  const Eigen::Vector3i n = (extent / step_m_).array().floor().cast<int>() + 1;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d p = min_world + step_m_ * Eigen::Vector3d(i, j, k);
        if (occupied_(p)) cells.push_back(p);
      }
  return cells;
}

bool PointOccupancyMap::Unknown(const Eigen::Vector3d& p_world) const { return unknown_ && unknown_(p_world); }

bool PointOccupancyMap::Free(const Eigen::Vector3d& p_world) const {
  return !Unknown(p_world) && !(occupied_ && occupied_(p_world));
}

}  // namespace nextview::planner
