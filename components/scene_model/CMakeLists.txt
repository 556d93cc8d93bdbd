# The scene-model server: core library nextview_scene_model_core (Bayes filter over
# the scene, OctoMap, persistence, marker geometry; no DDS) and the DDS node nextview_scene_model
# (what components/nextview links as nextview_<component>). OctoMap's headers stay inside
# occupancy_map.cpp.
find_package(octomap REQUIRED)

add_library(nextview_scene_model_core STATIC
  config.hpp
  markers.cpp
  markers.hpp
  occupancy_map.cpp
  occupancy_map.hpp
  registration.cpp
  registration.hpp
  server.cpp
  server.hpp
  voxel_markers.cpp
  voxel_markers.hpp
)
target_include_directories(nextview_scene_model_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nextview_scene_model_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(nextview_scene_model_core
  PUBLIC nextview_estimation nextview_config Eigen3::Eigen
  PRIVATE nextview_sim nextview_perception ${OCTOMAP_LIBRARIES} nextview_warnings)

add_library(nextview_scene_model STATIC marker_msgs.cpp marker_msgs.hpp node.cpp node.hpp)
target_include_directories(nextview_scene_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_scene_model
  PUBLIC nextview_scene_model_core nextview_component nextview_world
  PRIVATE nextview_msg_convert nextview_sim nextview_warnings)
