#pragma once
/// @file
/// The OctoMap of the table workspace: occupied, free and unknown voxels;
/// the unknown ones behind objects are the occluded space the planner wants to look into.
/// OctoMap's headers stay in occupancy_map.cpp.
///
/// Thread-safety: const members may run concurrently (OctoMap documents castRay as const);
/// Insert and Read need exclusive access.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace nextview::scene_model {

struct MapBounds {
  Eigen::Vector3d min_world_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d max_world_m{Eigen::Vector3d::Zero()};
  [[nodiscard]] bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min_world_m.array()).all() && (p.array() <= max_world_m.array()).all();
  }
};

enum class Occupancy { kUnknown, kFree, kOccupied };

class OccupancyMap {
 public:
  /// @pre resolution_m > 0, bounds.min < bounds.max, max_range_m > 0.
  OccupancyMap(double resolution_m, const MapBounds& bounds, double max_range_m);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap& other);
  OccupancyMap& operator=(const OccupancyMap& other);

  /// Inserts one cloud (world frame) seen from `p_world_sensor`: each ray clears the voxels
  /// it passes and marks its end occupied (OcTree::insertPointCloud, discretized), within the
  /// workspace only; rays are cut at max_range_m. Non-finite points are skipped.
  void Insert(std::span<const Eigen::Vector3f> points_world, const Eigen::Vector3d& p_world_sensor);

  /// State of the voxel at a point (kUnknown outside the workspace).
  [[nodiscard]] Occupancy At(const Eigen::Vector3d& p_world) const;
  /// True when an occupied voxel lies on the segment from -> to (to excluded by one voxel).
  [[nodiscard]] bool SegmentBlocked(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const;
  /// Centres of the workspace's voxels (at the map resolution) that are unknown.
  [[nodiscard]] std::vector<Eigen::Vector3d> UnknownVoxelCentres() const;
  /// Number of workspace voxels in each state (at the map resolution).
  struct Counts {
    std::size_t unknown{0}, free{0}, occupied{0};
  };
  [[nodiscard]] Counts CountVoxels() const;
  /// Calls `f(centre, state)` for every voxel of the map's bounds at the map resolution (x
  /// outermost, z innermost), as CountVoxels counts them.
  void ForEachVoxel(const std::function<void(const Eigen::Vector3d&, Occupancy)>& f) const;

  /// OcTree::writeBinaryData bytes (maximum-likelihood map): octomap_msgs/Octomap's `data`
  /// with binary = true and id "OcTree", as octomap_msgs' binaryMapToMsg fills it.
  [[nodiscard]] std::string BinaryData() const;
  /// The full map with probabilities (OcTree::write, a .ot file) for persistence.
  [[nodiscard]] std::string FullData() const;
  /// Replaces the map by FullData() output. @throws std::runtime_error when it is not one.
  void ReadFullData(const std::string& bytes);

  [[nodiscard]] double resolution_m() const { return resolution_m_; }
  [[nodiscard]] const MapBounds& bounds() const { return bounds_; }
  [[nodiscard]] std::size_t MemoryUsageBytes() const;
  [[nodiscard]] std::size_t LeafCount() const;
  /// Clouds inserted since start (or restore).
  [[nodiscard]] std::uint64_t clouds() const { return clouds_; }

 private:
  struct Tree;
  double resolution_m_;
  MapBounds bounds_;
  double max_range_m_;
  std::unique_ptr<Tree> tree_;
  std::uint64_t clouds_{0};
};

/// Layout of a sensor_msgs/PointCloud2 without the message type (core has no DDS types).
struct CloudLayout {
  struct Field {
    std::string name;
    std::uint32_t offset{0};
    std::uint8_t datatype{0};  ///< sensor_msgs/PointField constants: 7 = FLOAT32
    std::uint32_t count{1};
  };
  std::uint32_t width{0}, height{0}, point_step{0}, row_step{0};
  bool is_bigendian{false};
  std::vector<Field> fields;
};

/// The x, y, z (FLOAT32) of every point; non-finite points are skipped (organised clouds
/// mark holes with NaN).
/// @throws estimation::InvalidInput (kInvalidArgument) naming what is wrong: missing or
///   non-float32 x/y/z fields, fields past point_step, row_step < width * point_step, data
///   size != row_step * height, big endian.
std::vector<Eigen::Vector3f> ExtractXyz(const CloudLayout& layout, std::span<const std::uint8_t> data);

}  // namespace nextview::scene_model
