# Unit tests of the simulated world.
add_executable(nextview_sim_tests
  config_test.cpp
  database_test.cpp
  renderer_test.cpp
  scene_test.cpp
  test_database.cpp
)
target_link_libraries(nextview_sim_tests PRIVATE nextview_sim GTest::gtest_main nextview_warnings)
# The tests' small database is built once and cached in the build tree; scene files in
# tests/data/sim are hand-written bad inputs.
target_compile_definitions(nextview_sim_tests PRIVATE
  NEXTVIEW_SIM_TEST_CACHE="${CMAKE_CURRENT_BINARY_DIR}/test-db"
  NEXTVIEW_SIM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data/sim")
gtest_discover_tests(nextview_sim_tests DISCOVERY_TIMEOUT 60)
