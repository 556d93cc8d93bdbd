#include "common/dds/topic_names.hpp"

#include <gtest/gtest.h>

namespace nextview::dds {
namespace {

TEST(TopicNames, RosTopicGetsRtPrefix) {
  EXPECT_EQ(ToDdsTopicName("camera/pose"), "rt/camera/pose");
  EXPECT_EQ(ToDdsTopicName("/camera/left/image_raw"), "rt/camera/left/image_raw");
}

TEST(TopicNames, DdsTopicBackToRosName) {
  EXPECT_EQ(ToRosTopicName("rt/camera/pose"), "/camera/pose");
  EXPECT_EQ(ToRosTopicName("ros_discovery_info"), "ros_discovery_info");
}

TEST(TopicNames, InvalidRosNamesAreRejected) {
  for (const char* bad : {"", "/", "camera//pose", "camera/", "camera pose", "1camera", "camera-pose"})
    EXPECT_THROW(ToDdsTopicName(bad), std::invalid_argument) << bad;
}

TEST(TopicNames, DdsTypeNameToRos) {
  EXPECT_EQ(ToRosTypeName("sensor_msgs::msg::dds_::Image_"), "sensor_msgs/msg/Image");
  EXPECT_EQ(ToRosTypeName("HelloWorld"), "HelloWorld");
}

}  // namespace
}  // namespace nextview::dds
