# A second DDS implementation as an independent peer (the one several ROS 2 releases use).
enable_language(C)
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET nextview_cyclone_image_type FILES ros2_image.idl NO_TYPE_INFO)
add_executable(cyclone_image_peer image_peer.c)
target_link_libraries(cyclone_image_peer PRIVATE nextview_cyclone_image_type CycloneDDS::ddsc)

# A robot on Cyclone DDS: moves the camera to nextview's goal poses and publishes /tf.
idlc_generate(TARGET nextview_cyclone_robot_types FILES ros2_robot.idl NO_TYPE_INFO)
add_executable(cyclone_robot_peer robot_peer.c)
target_link_libraries(cyclone_robot_peer PRIVATE nextview_cyclone_robot_types CycloneDDS::ddsc m)
target_compile_options(cyclone_robot_peer PRIVATE -Wall -Wextra -Wshadow $<$<BOOL:${NEXTVIEW_WERROR}>:-Werror>)
