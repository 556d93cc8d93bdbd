add_executable(bench_dds_latency latency_bench.cpp)
target_compile_definitions(bench_dds_latency PRIVATE NEXTVIEW_DEFAULT_PROFILE="${PROJECT_SOURCE_DIR}/deploy/fastdds/default.xml")
target_link_libraries(bench_dds_latency PRIVATE nextview_dds fmt::fmt nextview_warnings)
