#pragma once
/// @file
/// The complete ROS 2 message definition of a type, as rosbag2 stores it in MCAP schemas: the
/// type's .msg text, then every type it depends on, each after a line of 80 '=' and
/// "MSG: pkg/msg/Name".

#include <optional>
#include <string>

namespace nextview::dds {

/// @param ros_type e.g. "sensor_msgs/msg/Image". @return nothing for a type nextview does not know.
std::optional<std::string> Ros2MessageDefinition(const std::string& ros_type);

/// "sensor_msgs/msg/Image" -> "sensor_msgs::msg::dds_::Image_" (the DDS type name ROS 2 uses).
std::string DdsTypeName(const std::string& ros_type);

}  // namespace nextview::dds
