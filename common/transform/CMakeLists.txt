# Timed transforms between named frames over ROS 1's tf2 (Debian's libtf2-dev). No DDS; the
# tf2 types stay in transform_buffer.cpp, which is compiled as C++17 because ROS 1's message
# headers do not compile as C++20 (they use std::allocator<void>::rebind). The header is plain
# C++17 and Eigen, and the object code links with the C++20 rest (one compiler, one ABI).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TF2 REQUIRED IMPORTED_TARGET tf2)
add_library(nextview_transform STATIC transform_buffer.cpp transform_buffer.hpp)
set_target_properties(nextview_transform PROPERTIES CXX_STANDARD 17)
target_include_directories(nextview_transform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_transform PUBLIC Eigen3::Eigen nextview_estimation PRIVATE nextview_log PkgConfig::TF2
  nextview_warnings)
