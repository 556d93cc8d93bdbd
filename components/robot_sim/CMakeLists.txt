# The robot simulator: the motion core (no DDS; unit-tested alone) and the node.
add_library(nextview_robot_sim STATIC motion.cpp motion.hpp)
target_include_directories(nextview_robot_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_robot_sim PUBLIC nextview_sim Eigen3::Eigen PRIVATE nextview_warnings)

add_library(nextview_robot_sim_node STATIC robot_sim.cpp robot_sim.hpp)
target_include_directories(nextview_robot_sim_node PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_robot_sim_node PUBLIC nextview_robot_sim nextview_component nextview_world
  PRIVATE nextview_msg_convert nextview_warnings)
