# Simulated world: object database, scenes, EGL/GLES renderer.
# Pure C++; no DDS. OpenCV stays inside imaging.cpp, GL/EGL inside renderer.cpp.

# OpenCV modules. Debian ships OpenCVConfig.cmake and opencv4.pc only in libopencv-dev, which
# pulls VTK and Qt (libopencv-viz-dev); with the module packages alone we find the headers
# and libraries ourselves. An installed OpenCVConfig.cmake is used when present.
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs features2d)
if(OpenCV_FOUND)
  add_library(nextview_sim_opencv INTERFACE)
  target_link_libraries(nextview_sim_opencv INTERFACE ${OpenCV_LIBS})
  target_include_directories(nextview_sim_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
else()
  find_path(NEXTVIEW_OPENCV_INCLUDE_DIR opencv2/features2d.hpp PATH_SUFFIXES opencv4)
  if(NOT NEXTVIEW_OPENCV_INCLUDE_DIR)
    message(FATAL_ERROR "OpenCV headers not found: apt-get install libopencv-core-dev "
                        "libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-features2d-dev")
  endif()
  add_library(nextview_sim_opencv INTERFACE)
  target_include_directories(nextview_sim_opencv SYSTEM INTERFACE ${NEXTVIEW_OPENCV_INCLUDE_DIR})
  foreach(module features2d imgcodecs imgproc flann core)
    find_library(NEXTVIEW_OPENCV_${module}_LIBRARY opencv_${module})
    if(NOT NEXTVIEW_OPENCV_${module}_LIBRARY)
      message(FATAL_ERROR "libopencv_${module}.so not found: apt-get install libopencv-${module}-dev")
    endif()
    target_link_libraries(nextview_sim_opencv INTERFACE ${NEXTVIEW_OPENCV_${module}_LIBRARY})
  endforeach()
endif()

# EGL + OpenGL ES 3 (headers from libegl-dev / libgles-dev, the driver from libegl-mesa0 +
# libgl1-mesa-dri, or the GPU vendor's).
find_path(NEXTVIEW_EGL_INCLUDE_DIR EGL/egl.h)
find_path(NEXTVIEW_GLES3_INCLUDE_DIR GLES3/gl3.h)
find_library(NEXTVIEW_EGL_LIBRARY EGL)
find_library(NEXTVIEW_GLES_LIBRARY GLESv2)
if(NOT NEXTVIEW_EGL_INCLUDE_DIR OR NOT NEXTVIEW_EGL_LIBRARY)
  message(FATAL_ERROR "EGL not found: apt-get install libegl-dev libegl-mesa0")
endif()
if(NOT NEXTVIEW_GLES3_INCLUDE_DIR OR NOT NEXTVIEW_GLES_LIBRARY)
  message(FATAL_ERROR "OpenGL ES 3 not found: apt-get install libgles-dev libgl1-mesa-dri")
endif()

add_library(nextview_sim STATIC
  camera.cpp
  database.cpp
  database_files.cpp
  hash.cpp
  imaging.cpp
  mesh.cpp
  motion_noise.cpp
  renderer.cpp
  rng.cpp
  scene.cpp
)
target_include_directories(nextview_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(nextview_sim SYSTEM PRIVATE ${NEXTVIEW_EGL_INCLUDE_DIR} ${NEXTVIEW_GLES3_INCLUDE_DIR})
target_link_libraries(nextview_sim
  PUBLIC nextview_estimation nextview_config Eigen3::Eigen
  PRIVATE nextview_sim_opencv ${NEXTVIEW_EGL_LIBRARY} ${NEXTVIEW_GLES_LIBRARY} nextview_warnings)
