# Recording throughput next to the disk's own write speed. Run by hand.
add_executable(bench_recorder bench_recorder.cpp)
target_link_libraries(bench_recorder PRIVATE nextview_mcap nextview_warnings)
