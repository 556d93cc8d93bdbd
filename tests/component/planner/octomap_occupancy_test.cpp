// The scene model's OctoMap (binary octomap_msgs/Octomap, as octomap_msgs' binaryMapToMsg
// writes it) as the planner's occupancy queries. No DDS needed.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>

#include "components/planner/planner_node.hpp"

namespace nextview::planner {
namespace {

octomap_msgs::msg::Octomap ToMsg(const octomap::OcTree& tree) {
  std::stringstream data;
  tree.writeBinaryData(data);
  const std::string bytes = data.str();
  octomap_msgs::msg::Octomap msg;
  msg.binary(true);
  msg.id("OcTree");
  msg.resolution(tree.getResolution());
  msg.data().assign(reinterpret_cast<const std::int8_t*>(bytes.data()),
                    reinterpret_cast<const std::int8_t*>(bytes.data()) + bytes.size());
  return msg;
}

TEST(OctomapOccupancyTest, WallBlocksSightLinesAndUnseenSpaceIsUnknown) {
  octomap::OcTree tree(0.02);
  // Free space x in [-0.3, 0.3], y in [-0.3, 0.3], z in [0, 0.3]; an occupied wall at x = 0.1.
  for (double x = -0.29; x < 0.3; x += 0.02)
    for (double y = -0.29; y < 0.3; y += 0.02)
      for (double z = 0.01; z < 0.3; z += 0.02) {
        const bool wall = std::abs(x - 0.11) < 0.011 && std::abs(y) < 0.15;
        tree.updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), wall);
      }
  const auto map = OccupancyFromOctomapMsg(ToMsg(tree));
  EXPECT_TRUE(map->SegmentOccupied({0.25, 0.0, 0.15}, {-0.2, 0.0, 0.15}));     // through the wall
  EXPECT_FALSE(map->SegmentOccupied({0.25, 0.25, 0.15}, {-0.2, 0.25, 0.15}));  // beside it
  EXPECT_FALSE(map->SegmentOccupied({0.25, 0.0, 0.15}, {0.16, 0.0, 0.15}));    // stops short of it
  EXPECT_FALSE(map->Unknown({0.0, 0.0, 0.1}));
  EXPECT_TRUE(map->Unknown({0.5, 0.5, 0.1}));

  // First non-free cell: the wall (occupied) about 0.13 m along; unknown space past the
  // mapped box's edge at x = 0.3; none on a free segment.
  const auto to_wall = map->FirstNonFree({0.25, 0.0, 0.15}, {-0.2, 0.0, 0.15});
  EXPECT_TRUE(to_wall.occupied);
  EXPECT_NEAR(to_wall.free_m, 0.13, 0.03);
  const auto to_unknown = map->FirstNonFree({0.0, 0.25, 0.15}, {0.6, 0.25, 0.15});
  EXPECT_FALSE(to_unknown.occupied);
  EXPECT_NEAR(to_unknown.free_m, 0.3, 0.03);
  const auto free = map->FirstNonFree({-0.2, 0.25, 0.15}, {0.2, 0.25, 0.15});
  EXPECT_FALSE(free.occupied);
  EXPECT_NEAR(free.free_m, 0.4, 1e-6);
  EXPECT_EQ(map->FirstNonFree({0.5, 0.5, 0.1}, {0.0, 0.0, 0.1}).free_m, 0.0);  // starts in unknown space
}

TEST(OctomapOccupancyTest, RejectsWhatItCannotRead) {
  octomap::OcTree tree(0.05);
  tree.updateNode(octomap::point3d(0, 0, 0), true);
  auto msg = ToMsg(tree);
  auto wrong_id = msg;
  wrong_id.id("ColorOcTree");
  EXPECT_THROW(OccupancyFromOctomapMsg(wrong_id), std::invalid_argument);
  auto full = msg;
  full.binary(false);
  EXPECT_THROW(OccupancyFromOctomapMsg(full), std::invalid_argument);
  auto bad_resolution = msg;
  bad_resolution.resolution(-1);
  EXPECT_THROW(OccupancyFromOctomapMsg(bad_resolution), std::invalid_argument);
  EXPECT_NO_THROW(OccupancyFromOctomapMsg(msg));
}

}  // namespace
}  // namespace nextview::planner
