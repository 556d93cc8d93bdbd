# Benchmark of the estimation core; run by hand, not registered with ctest.
add_executable(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE nextview_estimation benchmark::benchmark nextview_warnings)
