#pragma once
/// @file
/// ROS 2 <-> DDS topic names, in one place: ROS topic "camera/pose" (or "/camera/pose")
/// travels on the DDS topic "rt/camera/pose", as every ROS 2 RMW names it.

#include <string>
#include <string_view>

namespace nextview::dds {

/// "camera/pose" or "/camera/pose" -> "rt/camera/pose".
/// @throws std::invalid_argument for an empty name, "//", a trailing '/' or characters ROS 2
///         does not allow (only [A-Za-z0-9_/~{}] are).
std::string ToDdsTopicName(std::string_view ros_topic);

/// "rt/camera/pose" -> "/camera/pose"; names without the prefix are returned unchanged.
std::string ToRosTopicName(std::string_view dds_topic);

/// "sensor_msgs::msg::dds_::Image_" -> "sensor_msgs/msg/Image"; unchanged if not of that form.
std::string ToRosTypeName(std::string_view dds_type);

}  // namespace nextview::dds
