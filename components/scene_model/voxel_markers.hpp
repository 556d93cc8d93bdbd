#pragma once
/// @file
/// What scene_model/octomap_markers shows, as plain geometry: the OctoMap's occupied voxels
/// and the workspace's unknown ones as cubes on a grid of `voxel_m` (the map's resolution or
/// a coarser one). The node turns this into two CUBE_LIST markers.

#include <Eigen/Core>
#include <vector>

#include "components/scene_model/occupancy_map.hpp"

namespace nextview::scene_model {

struct VoxelMarkers {
  /// Edge of every cube (the CUBE_LIST's scale).
  double voxel_m{0.0};
  /// Cube centres, world frame.
  std::vector<Eigen::Vector3d> occupied_centres_world_m;
  std::vector<Eigen::Vector3d> unknown_centres_world_m;
};

/// The map on a grid of cubes of edge `voxel_m` anchored at `workspace.min_world_m` (cube k
/// spans min + k * voxel_m .. min + (k + 1) * voxel_m on each axis). Every map voxel (at the
/// map's resolution, over the map's bounds) falls in the cube that holds its centre. A cube is
/// **occupied** when one of its map voxels is; otherwise **unknown** when most (more than half)
/// of its map voxels inside `workspace` were never observed: unknown space is shown inside the
/// workspace box only (above it the map holds tall objects' tops, not space to explore). At
/// voxel_m equal to the map's resolution this is the map itself; a cube at the workspace's far
/// side may reach past it when the box is no multiple of voxel_m.
/// @pre voxel_m >= map.resolution_m(), workspace.min < workspace.max.
VoxelMarkers MakeVoxelMarkers(const OccupancyMap& map, const MapBounds& workspace, double voxel_m);

}  // namespace nextview::scene_model
