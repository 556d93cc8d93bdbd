#include "components/scene_model/voxel_markers.hpp"

#include <cmath>
#include <cstdint>

#include "common/estimation/check.hpp"

namespace nextview::scene_model {
namespace {

/// Map voxels per cube, by state.
struct Cube {
  std::uint32_t occupied{0};
  std::uint32_t unknown_in_workspace{0};
  std::uint32_t in_workspace{0};
};

}  // namespace

VoxelMarkers MakeVoxelMarkers(const OccupancyMap& map, const MapBounds& workspace, double voxel_m) {
  NEXTVIEW_EST_CHECK(voxel_m >= map.resolution_m() * (1.0 - 1e-9), "voxel markers finer than the map");
  NEXTVIEW_EST_CHECK((workspace.min_world_m.array() < workspace.max_world_m.array()).all(), "empty workspace");
  const Eigen::Vector3d& origin = workspace.min_world_m;
  // The cubes the map's bounds reach, indexed from `first`.
  const auto index_of = [&](const Eigen::Vector3d& p) {
    return ((p - origin) / voxel_m).array().floor().cast<long>().matrix().eval();
  };
  const Eigen::Vector3<long> first = index_of(map.bounds().min_world_m);
  const Eigen::Vector3<long> count = (index_of(map.bounds().max_world_m) - first).array() + 1;
  std::vector<Cube> cubes(static_cast<std::size_t>(count.prod()));
  const auto flat = [&](const Eigen::Vector3<long>& k) {
    const Eigen::Vector3<long> i = k - first;
    return static_cast<std::size_t>((i.x() * count.y() + i.y()) * count.z() + i.z());
  };
  map.ForEachVoxel([&](const Eigen::Vector3d& p, Occupancy state) {
    Cube& cube = cubes[flat(index_of(p))];
    if (state == Occupancy::kOccupied) ++cube.occupied;
    if (!workspace.Contains(p)) return;
    ++cube.in_workspace;
    if (state == Occupancy::kUnknown) ++cube.unknown_in_workspace;
  });
  VoxelMarkers markers;
  markers.voxel_m = voxel_m;
  for (long x = 0; x < count.x(); ++x)
    for (long y = 0; y < count.y(); ++y)
      for (long z = 0; z < count.z(); ++z) {
        const Eigen::Vector3<long> k = first + Eigen::Vector3<long>(x, y, z);
        const Cube& cube = cubes[flat(k)];
        const Eigen::Vector3d centre = origin + voxel_m * (k.cast<double>().array() + 0.5).matrix();
        if (cube.occupied > 0) {
          markers.occupied_centres_world_m.push_back(centre);
        } else if (2 * cube.unknown_in_workspace > cube.in_workspace) {
          markers.unknown_centres_world_m.push_back(centre);
        }
      }
  return markers;
}

}  // namespace nextview::scene_model
