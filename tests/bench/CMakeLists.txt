# Benchmarks: built with the tests, run by hand (see README, "Benchmarks"); never timed in ctest.
add_subdirectory(dds)
add_subdirectory(estimation)
add_subdirectory(sim)

foreach(component recognizer scene_model planner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
