# Benchmark of the planner core; run by hand (build/bench_planner), not by ctest.
add_executable(bench_planner bench_planner.cpp)
target_include_directories(bench_planner PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/planner)
target_link_libraries(bench_planner PRIVATE nextview_planner_core nextview_warnings)
