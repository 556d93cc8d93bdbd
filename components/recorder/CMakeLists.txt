find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)

# MCAP without DDS: the file format core.
add_library(nextview_mcap STATIC mcap.cpp mcap.hpp ros2_schema.cpp ros2_schema.hpp)
target_include_directories(nextview_mcap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_mcap PUBLIC nextview_msg_definitions PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 nextview_warnings)

# Every topic of a known type read raw as writers come and go (the recorder's and the Foxglove
# bridge's input).
add_library(nextview_topic_tap STATIC topic_tap.cpp topic_tap.hpp)
target_include_directories(nextview_topic_tap PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_topic_tap PUBLIC nextview_mcap nextview_dds nextview_log PRIVATE nextview_warnings)

# record / replay over DDS.
add_library(nextview_recorder STATIC recorder.cpp recorder.hpp)
target_include_directories(nextview_recorder PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_recorder PUBLIC nextview_mcap nextview_topic_tap nextview_dds nextview_log
  PRIVATE nextview_warnings)
