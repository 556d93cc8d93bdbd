# The recognizer: core library (no DDS) nextview_recognizer, and the DDS node
# nextview_recognizer_node. recognizer.hpp, calibrate.hpp and stereo_cloud.hpp speak Eigen and
# sim::Image; the stage headers (view_model, stereo_matching, feature_database, pose_fitting,
# detections) use OpenCV types: their callers link nextview_sim_opencv. PCL only in stereo_cloud.cpp.

# calib3d (StereoSGBM) beside the modules common/sim finds.
find_path(NEXTVIEW_OPENCV_CALIB3D_INCLUDE_DIR opencv2/calib3d.hpp PATH_SUFFIXES opencv4)
find_library(NEXTVIEW_OPENCV_CALIB3D_LIBRARY opencv_calib3d)
if(NOT NEXTVIEW_OPENCV_CALIB3D_INCLUDE_DIR OR NOT NEXTVIEW_OPENCV_CALIB3D_LIBRARY)
  message(FATAL_ERROR "OpenCV calib3d not found (recognizer stereo): apt-get install libopencv-calib3d-dev")
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common filters)

add_library(nextview_recognizer STATIC
  calibrate.cpp
  calibrate.hpp
  detections.cpp
  detections.hpp
  feature_database.cpp
  feature_database.hpp
  opencv_image.hpp
  pose_fitting.cpp
  pose_fitting.hpp
  recognizer.cpp
  recognizer.hpp
  recognizer_config.hpp
  stereo_cloud.cpp
  stereo_cloud.hpp
  stereo_matching.cpp
  stereo_matching.hpp
  view_model.cpp
  view_model.hpp
)
target_include_directories(nextview_recognizer PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nextview_recognizer SYSTEM PRIVATE ${NEXTVIEW_OPENCV_CALIB3D_INCLUDE_DIR} ${PCL_INCLUDE_DIRS})
# The measurement model shipped in the source tree is the default (no install step).
target_compile_definitions(nextview_recognizer PRIVATE
  NEXTVIEW_RECOGNIZER_DEFAULT_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/data/measurement_model.yaml")
target_link_libraries(nextview_recognizer
  PUBLIC nextview_perception nextview_sim nextview_estimation nextview_config Eigen3::Eigen
  PRIVATE nextview_sim_opencv ${NEXTVIEW_OPENCV_CALIB3D_LIBRARY} ${PCL_COMMON_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
          nextview_warnings)

add_library(nextview_recognizer_node STATIC recognizer_node.cpp recognizer_node.hpp)
target_link_libraries(nextview_recognizer_node
  PUBLIC nextview_recognizer nextview_component nextview_camera_pose_input nextview_msg_convert nextview_world
  PRIVATE nextview_warnings)
