add_library(nextview_component STATIC
  component.hpp
  runner.cpp runner.hpp
  status.cpp status.hpp)
target_include_directories(nextview_component PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_component PUBLIC nextview_dds nextview_log Threads::Threads PRIVATE nextview_warnings)

# Camera poses by image stamp from camera/pose or /tf and /tf_static, for the components that
# take images (a library of its own so that only they link tf2).
add_library(nextview_camera_pose_input STATIC camera_pose_input.cpp camera_pose_input.hpp)
target_link_libraries(nextview_camera_pose_input PUBLIC nextview_component nextview_transform
  PRIVATE nextview_msg_convert nextview_warnings)
