# Benchmarks: built with the tests, run by hand (see README, "Benchmarks"); never timed in ctest.
add_subdirectory(dds)
add_subdirectory(estimation)
add_subdirectory(sim)
add_subdirectory(recorder)
add_subdirectory(foxglove)

add_subdirectory(recognizer)
add_subdirectory(scene_model)
add_subdirectory(planner)
