# The camera component: sources (sim, files, v4l2) and the DDS node.
# OpenCV (imgcodecs for the files source, videoio for v4l2) stays inside opencv_io.cpp.
find_path(NEXTVIEW_OPENCV_VIDEOIO_INCLUDE_DIR opencv2/videoio.hpp PATH_SUFFIXES opencv4)
find_library(NEXTVIEW_OPENCV_VIDEOIO_LIBRARY opencv_videoio)
if(NOT NEXTVIEW_OPENCV_VIDEOIO_INCLUDE_DIR OR NOT NEXTVIEW_OPENCV_VIDEOIO_LIBRARY)
  message(FATAL_ERROR "OpenCV videoio not found (camera v4l2 source): apt-get install libopencv-videoio-dev")
endif()

add_library(nextview_camera STATIC
  camera.cpp
  camera.hpp
  arrival.cpp
  arrival.hpp
  frames.cpp
  frames.hpp
  opencv_io.cpp
  source.cpp
  source.hpp
)
target_include_directories(nextview_camera PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nextview_camera SYSTEM PRIVATE ${NEXTVIEW_OPENCV_VIDEOIO_INCLUDE_DIR})
target_link_libraries(nextview_camera
  PUBLIC nextview_component nextview_camera_pose_input nextview_sim nextview_world
  PRIVATE nextview_msg_convert nextview_sim_opencv ${NEXTVIEW_OPENCV_VIDEOIO_LIBRARY} nextview_warnings)
