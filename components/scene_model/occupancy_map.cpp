#include "components/scene_model/occupancy_map.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "common/estimation/errors.hpp"

namespace nextview::scene_model {
namespace {

octomap::point3d ToPoint(const Eigen::Vector3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

}  // namespace

struct OccupancyMap::Tree {
  octomap::OcTree tree;
  // Only the table workspace is mapped: rays through the room beyond it change nothing.
  Tree(double resolution_m, const MapBounds& bounds) : tree(resolution_m) {
    octomap::point3d min = ToPoint(bounds.min_world_m), max = ToPoint(bounds.max_world_m);
    tree.setBBXMin(min);
    tree.setBBXMax(max);
    tree.useBBXLimit(true);
  }
};

OccupancyMap::OccupancyMap(double resolution_m, const MapBounds& bounds, double max_range_m)
    : resolution_m_(resolution_m),
      bounds_(bounds),
      max_range_m_(max_range_m),
      tree_(std::make_unique<Tree>(resolution_m, bounds)) {}

OccupancyMap::~OccupancyMap() = default;

OccupancyMap::OccupancyMap(const OccupancyMap& other)
    : resolution_m_(other.resolution_m_),
      bounds_(other.bounds_),
      max_range_m_(other.max_range_m_),
      tree_(std::make_unique<Tree>(other.resolution_m_, other.bounds_)),
      clouds_(other.clouds_) {
  ReadFullData(other.FullData());
  clouds_ = other.clouds_;
}

OccupancyMap& OccupancyMap::operator=(const OccupancyMap& other) {
  if (this != &other) {
    OccupancyMap copy(other);
    resolution_m_ = copy.resolution_m_;
    bounds_ = copy.bounds_;
    max_range_m_ = copy.max_range_m_;
    tree_ = std::move(copy.tree_);
    clouds_ = copy.clouds_;
  }
  return *this;
}

void OccupancyMap::Insert(std::span<const Eigen::Vector3f> points_world, const Eigen::Vector3d& p_world_sensor) {
  octomap::Pointcloud cloud;
  cloud.reserve(points_world.size());
  for (const auto& p : points_world)
    if (p.allFinite()) cloud.push_back(p.x(), p.y(), p.z());
  // discretize: one ray per end voxel (a stereo cloud has many points per voxel), which is
  // what keeps an insertion of a 640x480 cloud fast; the result differs from per-point rays
  // only in which of the grazing rays clear a voxel.
  // lazy_eval: inner nodes are updated once per cloud instead of once per voxel.
  tree_->tree.insertPointCloud(cloud, ToPoint(p_world_sensor), max_range_m_, /*lazy_eval=*/true,
                               /*discretize=*/true);
  tree_->tree.updateInnerOccupancy();
  tree_->tree.prune();  // lazy evaluation skips pruning; without it the map grows ~3x
  ++clouds_;
}

Occupancy OccupancyMap::At(const Eigen::Vector3d& p_world) const {
  if (!bounds_.Contains(p_world)) return Occupancy::kUnknown;
  const octomap::OcTreeNode* node = tree_->tree.search(ToPoint(p_world));
  if (node == nullptr) return Occupancy::kUnknown;
  return tree_->tree.isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
}

bool OccupancyMap::SegmentBlocked(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const {
  const Eigen::Vector3d d = to_world - from_world;
  const double length = d.norm() - resolution_m_;
  if (length <= 0) return false;
  octomap::point3d end;
  return tree_->tree.castRay(ToPoint(from_world), ToPoint(d / d.norm()), end, /*ignoreUnknownCells=*/true, length);
}

namespace {
template <class F>
void ForEachWorkspaceVoxel(const MapBounds& b, double res, F&& f) {
  const auto n = ((b.max_world_m - b.min_world_m) / res).array().floor().cast<long>();
  for (long ix = 0; ix < n.x(); ++ix)
    for (long iy = 0; iy < n.y(); ++iy)
      for (long iz = 0; iz < n.z(); ++iz)
        f(Eigen::Vector3d(b.min_world_m + res * Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5)));
}
}  // namespace

std::vector<Eigen::Vector3d> OccupancyMap::UnknownVoxelCentres() const {
  std::vector<Eigen::Vector3d> out;
  ForEachWorkspaceVoxel(bounds_, resolution_m_, [&](const Eigen::Vector3d& p) {
    if (At(p) == Occupancy::kUnknown) out.push_back(p);
  });
  return out;
}

OccupancyMap::Counts OccupancyMap::CountVoxels() const {
  Counts counts;
  ForEachWorkspaceVoxel(bounds_, resolution_m_, [&](const Eigen::Vector3d& p) {
    switch (At(p)) {
      case Occupancy::kUnknown:
        ++counts.unknown;
        break;
      case Occupancy::kFree:
        ++counts.free;
        break;
      case Occupancy::kOccupied:
        ++counts.occupied;
        break;
    }
  });
  return counts;
}

void OccupancyMap::ForEachVoxel(const std::function<void(const Eigen::Vector3d&, Occupancy)>& f) const {
  ForEachWorkspaceVoxel(bounds_, resolution_m_, [&](const Eigen::Vector3d& p) { f(p, At(p)); });
}

std::string OccupancyMap::BinaryData() const {
  std::stringstream out;
  tree_->tree.writeBinaryData(out);
  return out.str();
}

std::string OccupancyMap::FullData() const {
  std::stringstream out;
  tree_->tree.writeData(out);
  return out.str();
}

void OccupancyMap::ReadFullData(const std::string& bytes) {
  auto fresh = std::make_unique<Tree>(resolution_m_, bounds_);
  if (!bytes.empty()) {
    std::istringstream in(bytes);
    fresh->tree.readData(in);
    if (!in) throw std::runtime_error("octomap data is truncated or malformed");
  }
  tree_ = std::move(fresh);
}

std::size_t OccupancyMap::MemoryUsageBytes() const { return tree_->tree.memoryUsage(); }
std::size_t OccupancyMap::LeafCount() const { return tree_->tree.getNumLeafNodes(); }

std::vector<Eigen::Vector3f> ExtractXyz(const CloudLayout& layout, std::span<const std::uint8_t> data) {
  using estimation::InvalidInput;
  using estimation::InvalidInputKind;
  auto fail = [](const std::string& what) { throw InvalidInput(InvalidInputKind::kInvalidArgument, what); };
  if (layout.is_bigendian) fail("is_bigendian: big-endian clouds are not supported");
  std::uint32_t offsets[3] = {0, 0, 0};
  const char* names[3] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    const CloudLayout::Field* found = nullptr;
    for (const auto& f : layout.fields)
      if (f.name == names[axis]) found = &f;
    if (found == nullptr) fail(std::string("fields: no field ") + names[axis]);
    if (found->datatype != 7 || found->count != 1)
      fail(std::string("fields.") + names[axis] + ": must be one FLOAT32 (datatype 7), got datatype " +
           std::to_string(found->datatype) + " count " + std::to_string(found->count));
    if (std::uint64_t{found->offset} + 4 > layout.point_step)
      fail(std::string("fields.") + names[axis] + ".offset: " + std::to_string(found->offset) +
           " + 4 exceeds point_step " + std::to_string(layout.point_step));
    offsets[axis] = found->offset;
  }
  if (std::uint64_t{layout.row_step} < std::uint64_t{layout.width} * layout.point_step)
    fail("row_step: " + std::to_string(layout.row_step) + " < width * point_step (" +
         std::to_string(std::uint64_t{layout.width} * layout.point_step) + ")");
  if (std::uint64_t{layout.row_step} * layout.height != data.size())
    fail("data: " + std::to_string(data.size()) + " bytes, row_step * height is " +
         std::to_string(std::uint64_t{layout.row_step} * layout.height));
  std::vector<Eigen::Vector3f> points;
  points.reserve(std::size_t{layout.width} * layout.height);
  for (std::uint32_t row = 0; row < layout.height; ++row) {
    const std::uint8_t* base = data.data() + std::size_t{row} * layout.row_step;
    for (std::uint32_t col = 0; col < layout.width; ++col) {
      const std::uint8_t* point = base + std::size_t{col} * layout.point_step;
      Eigen::Vector3f p;
      for (int axis = 0; axis < 3; ++axis) std::memcpy(&p[axis], point + offsets[axis], sizeof(float));
      if (p.allFinite()) points.push_back(p);
    }
  }
  return points;
}

}  // namespace nextview::scene_model
