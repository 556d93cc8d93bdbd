# A second DDS implementation as an independent peer (the one several ROS 2 releases use).
enable_language(C)
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET nextview_cyclone_image_type FILES ros2_image.idl NO_TYPE_INFO)
add_executable(cyclone_image_peer image_peer.c)
target_link_libraries(cyclone_image_peer PRIVATE nextview_cyclone_image_type CycloneDDS::ddsc)
