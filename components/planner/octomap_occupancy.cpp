// The only file that includes OctoMap: the scene model's map as the planner's OccupancyMap.
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "components/planner/planner_node.hpp"

namespace nextview::planner {
namespace {

/// A map cell coarser than this (m) is no map of a table top: the message is malformed.
constexpr double kMaxResolutionM = 10.0;

class OctomapOccupancy final : public OccupancyMap {
 public:
  explicit OctomapOccupancy(std::unique_ptr<octomap::OcTree> tree) : tree_(std::move(tree)) {}

  // castRay and search are const and documented safe to call from several threads at once.
  bool SegmentOccupied(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const override {
    const Eigen::Vector3d d = to_world - from_world;
    const double length = d.norm();
    if (length <= 0) return false;
    const octomap::point3d origin(static_cast<float>(from_world.x()), static_cast<float>(from_world.y()),
                                  static_cast<float>(from_world.z()));
    const octomap::point3d direction(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z()));
    octomap::point3d end;
    // Unknown cells do not block a sight line: only space seen occupied does.
    return tree_->castRay(origin, direction, end, /*ignoreUnknownCells=*/true, length);
  }

  bool Unknown(const Eigen::Vector3d& p_world) const override {
    return tree_->search(p_world.x(), p_world.y(), p_world.z()) == nullptr;
  }

  bool Free(const Eigen::Vector3d& p_world) const override {
    const auto* node = tree_->search(p_world.x(), p_world.y(), p_world.z());
    return node != nullptr && !tree_->isNodeOccupied(node);
  }

  SightLine FirstNonFree(const Eigen::Vector3d& from_world, const Eigen::Vector3d& to_world) const override {
    const Eigen::Vector3d d = to_world - from_world;
    const double length = d.norm();
    if (length <= 0) return {0.0, false};
    if (Unknown(from_world)) return {0.0, false};
    const octomap::point3d origin(static_cast<float>(from_world.x()), static_cast<float>(from_world.y()),
                                  static_cast<float>(from_world.z()));
    const octomap::point3d direction(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z()));
    octomap::point3d end;
    // With unknown cells not ignored, castRay stops at the first occupied (true) or unknown
    // (false, `end` in it) cell, or at the range (false, `end` on free space).
    const bool occupied = tree_->castRay(origin, direction, end, /*ignoreUnknownCells=*/false, length);
    const double reached = std::min(length, static_cast<double>((end - origin).norm()));
    if (occupied) return {reached, true};
    return {Unknown(Eigen::Vector3d(end.x(), end.y(), end.z())) ? reached : length, false};
  }

  std::vector<Eigen::Vector3d> OccupiedCells(const Eigen::Vector3d& min_world,
                                             const Eigen::Vector3d& max_world) const override {
    std::vector<Eigen::Vector3d> cells;
    const octomap::point3d lo(static_cast<float>(min_world.x()), static_cast<float>(min_world.y()),
                              static_cast<float>(min_world.z()));
    const octomap::point3d hi(static_cast<float>(max_world.x()), static_cast<float>(max_world.y()),
                              static_cast<float>(max_world.z()));
    for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it)
      if (tree_->isNodeOccupied(*it)) cells.emplace_back(it.getX(), it.getY(), it.getZ());
    return cells;
  }

 private:
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace

std::unique_ptr<OccupancyMap> OccupancyFromOctomapMsg(const octomap_msgs::msg::Octomap& msg) {
  // What octomap_msgs' binaryMsgToMap accepts: a binary OcTree.
  if (!msg.binary()) throw std::invalid_argument("binary: only binary maps (OcTree::writeBinary) are read");
  if (msg.id() != "OcTree") throw std::invalid_argument("id: '" + msg.id() + "' is not OcTree");
  if (!std::isfinite(msg.resolution()) || msg.resolution() <= 0.0 || msg.resolution() > kMaxResolutionM)
    throw std::invalid_argument("resolution: " + std::to_string(msg.resolution()) + " is not in (0, 10] m");
  auto tree = std::make_unique<octomap::OcTree>(msg.resolution());
  std::stringstream data(std::string(reinterpret_cast<const char*>(msg.data().data()), msg.data().size()));
  if (!msg.data().empty() && !tree->readBinaryData(data))
    throw std::invalid_argument("data: not a readable binary OcTree");
  return std::make_unique<OctomapOccupancy>(std::move(tree));
}

}  // namespace nextview::planner
