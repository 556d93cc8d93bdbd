#pragma once
/// @file
/// The scene model's visualization messages, from the core's plain geometry (markers.hpp,
/// voxel_markers.hpp): scene_model/markers, /tf and scene_model/octomap_markers. Pure
/// functions of their inputs (the node stamps and publishes them).

#include <string>

#include "builtin_interfaces/msg/Time.h"
#include "common/estimation/scene.hpp"
#include "components/scene_model/markers.hpp"
#include "components/scene_model/voxel_markers.hpp"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace nextview::scene_model {

/// scene_model/markers: a DELETEALL first (merged, pruned or removed components vanish), then
/// per mixture component `translation_97`, `rotation_axis`, `rotation_97` (ids 1, 2, ... over
/// all components; one colour per instance, alpha by weight), and per object a `label`
/// (TEXT_VIEW_FACING) and a `shape` (ids = instance ids): its most probable class's shape at
/// its dominant component's mean, CUBE (box), CYLINDER or TRIANGLE_LIST (revolved profile, in
/// the object frame), coloured by class (ClassColour), alpha ShapeAlpha(probability).
/// Every marker in `frame_id`.
visualization_msgs::msg::MarkerArray MakeMarkerArray(const estimation::Scene& scene,
                                                     const ClassGeometryLookup& geometry, const std::string& frame_id,
                                                     const builtin_interfaces::msg::Time& stamp);

/// /tf: per object `frame_id` -> object_<instance_id> at its dominant component's mean.
tf2_msgs::msg::TFMessage MakeObjectTf(const estimation::Scene& scene, const std::string& frame_id,
                                      const builtin_interfaces::msg::Time& stamp);

/// scene_model/octomap_markers: a DELETEALL, then CUBE_LIST `occupied` (id 0, blue) and
/// `unknown` (id 1, translucent grey), cubes of edge voxels.voxel_m, in `frame_id`.
visualization_msgs::msg::MarkerArray MakeOctomapMarkerArray(const VoxelMarkers& voxels, const std::string& frame_id,
                                                            const builtin_interfaces::msg::Time& stamp);

}  // namespace nextview::scene_model
