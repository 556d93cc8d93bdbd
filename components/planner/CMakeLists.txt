# The planner. nextview_planner_core: the core, no DDS (what the unit tests and the
# benchmark link); nextview_planner: the DDS node on top (what the nextview program links).
add_library(nextview_planner_core STATIC
  belief.cpp
  belief.hpp
  evaluation.cpp
  evaluation.hpp
  exploration_tour.cpp
  exploration_tour.hpp
  lookahead.cpp
  lookahead.hpp
  occupancy.cpp
  occupancy.hpp
  plan.hpp
  planner.cpp
  planner.hpp
  planner_config.cpp
  planner_config.hpp
  policies.cpp
  policies.hpp
  poses.cpp
  poses.hpp
  prediction.cpp
  prediction.hpp
  unknown_space.cpp
  unknown_space.hpp
  viewpoint_markers.cpp
  viewpoint_markers.hpp
  worker_pool.cpp
  worker_pool.hpp
)
target_include_directories(nextview_planner_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_planner_core
  PUBLIC nextview_perception nextview_sim nextview_estimation nextview_config Threads::Threads
  PRIVATE nextview_warnings)

# The node: DDS, message conversion, and OctoMap (only in octomap_occupancy.cpp).
find_package(octomap REQUIRED)
add_library(nextview_planner STATIC
  octomap_occupancy.cpp
  planner_node.cpp
  planner_node.hpp
)
target_include_directories(nextview_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nextview_planner SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(nextview_planner
  PUBLIC nextview_planner_core nextview_component nextview_camera_pose_input nextview_msg_convert nextview_idl
         nextview_world
  PRIVATE ${OCTOMAP_LIBRARIES} nextview_warnings)
