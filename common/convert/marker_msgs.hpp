#pragma once
/// @file
/// The parts of visualization_msgs/Marker every marker publisher sets the same way.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/Point.h"
#include "visualization_msgs/msg/Marker.h"

namespace nextview::convert {

/// A marker to ADD: frame, stamp, namespace, id and type set, identity orientation (RViz and
/// Foxglove warn about a zero quaternion).
visualization_msgs::msg::Marker MakeMarker(const std::string& frame_id, const builtin_interfaces::msg::Time& stamp,
                                           const char* ns, std::int32_t id, std::int32_t type);

/// A point of a LINE_LIST, CUBE_LIST or TRIANGLE_LIST.
geometry_msgs::msg::Point ToPointMsg(const Eigen::Vector3d& p);

/// DELETEALL, first in an array: markers of an earlier array that this one does not repeat vanish.
visualization_msgs::msg::Marker DeleteAllMarkers(const std::string& frame_id,
                                                 const builtin_interfaces::msg::Time& stamp);

}  // namespace nextview::convert
