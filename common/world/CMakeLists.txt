# The world every component shares: frame, workspace box, viewpoints (file or ring). No DDS.
add_library(nextview_world STATIC world.cpp world.hpp viewpoints_file.cpp)
target_include_directories(nextview_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_world
  PUBLIC nextview_config nextview_sim Eigen3::Eigen yaml-cpp
  PRIVATE fmt::fmt nextview_warnings)
