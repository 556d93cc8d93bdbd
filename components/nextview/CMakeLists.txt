add_library(nextview_app STATIC children.cpp children.hpp demo.cpp demo.hpp episode.cpp episode.hpp eval.cpp eval.hpp
  launch.cpp launch.hpp registry.cpp registry.hpp)
target_include_directories(nextview_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_app PUBLIC nextview_component nextview_diagnostics nextview_recorder nextview_camera
  nextview_evaluator nextview_msg_convert nextview_recognizer_node nextview_scene_model nextview_planner
  PRIVATE nextview_warnings)

add_executable(nextview main.cpp)
target_link_libraries(nextview PRIVATE nextview_app CLI11::CLI11 nextview_warnings)
