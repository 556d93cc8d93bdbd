# Benchmark of the simulated world: database build time, stereo frames per second.
# Run by hand, not registered with ctest.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE nextview_sim nextview_warnings)
target_compile_definitions(bench_sim PRIVATE NEXTVIEW_SIM_BENCH_DB="${PROJECT_BINARY_DIR}/sim-db")
