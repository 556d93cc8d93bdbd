# The built-in default profile: deploy/fastdds/default.xml, compiled in so the binary works
# wherever it is copied.
set(profile_xml ${PROJECT_SOURCE_DIR}/deploy/fastdds/default.xml)
set(profile_cpp ${CMAKE_CURRENT_BINARY_DIR}/default_profile.cpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${profile_xml})
file(READ ${profile_xml} NEXTVIEW_PROFILE_XML)
file(CONFIGURE OUTPUT ${profile_cpp} CONTENT
"// Generated from deploy/fastdds/default.xml by common/dds/CMakeLists.txt.
#include \"common/dds/participant.hpp\"
namespace nextview::dds {
const std::string& DefaultProfilesXml() {
  static const std::string xml = R\"nextview_xml(\${NEXTVIEW_PROFILE_XML})nextview_xml\";
  return xml;
}
}  // namespace nextview::dds
")

add_library(nextview_dds STATIC
  discovery.cpp discovery.hpp
  discovery_servers.cpp discovery_servers.hpp
  duration.hpp
  endpoint.cpp endpoint.hpp
  guarded_type.hpp
  participant.cpp participant.hpp
  qos.cpp qos.hpp
  raw_type.cpp raw_type.hpp
  security.cpp security.hpp
  topic_names.cpp topic_names.hpp
  waitset_loop.cpp waitset_loop.hpp
  ${profile_cpp})
target_include_directories(nextview_dds PUBLIC ${PROJECT_SOURCE_DIR})
find_package(OpenSSL REQUIRED)
target_link_libraries(nextview_dds PUBLIC nextview_idl nextview_config fastrtps PRIVATE OpenSSL::Crypto nextview_warnings)

# ROS 2 message definitions (rosbag2's and Foxglove's schemas) and the topic tap: every topic
# of a known type read raw as writers come and go (the recorder's and the Foxglove bridge's input).
add_library(nextview_ros2_schema STATIC ros2_schema.cpp ros2_schema.hpp)
target_include_directories(nextview_ros2_schema PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_ros2_schema PUBLIC nextview_msg_definitions PRIVATE nextview_warnings)
add_library(nextview_topic_tap STATIC topic_tap.cpp topic_tap.hpp)
target_include_directories(nextview_topic_tap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_topic_tap PUBLIC nextview_dds PRIVATE nextview_ros2_schema nextview_log nextview_warnings)
