find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# MCAP without DDS: the file format core.
add_library(nextview_mcap STATIC mcap.cpp mcap.hpp)
target_include_directories(nextview_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 nextview_warnings)

# record / replay over DDS.
add_library(nextview_recorder STATIC recorder.cpp recorder.hpp)
target_include_directories(nextview_recorder PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_recorder PUBLIC nextview_mcap nextview_topic_tap nextview_ros2_schema nextview_dds nextview_log
  PRIVATE nextview_warnings)
