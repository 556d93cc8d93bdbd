# The planner's core; a small object database cached in the build tree.
add_executable(nextview_planner_unit_tests
  exploration_test.cpp
  exploration_tour_test.cpp
  prediction_test.cpp
  steps_test.cpp
  strategies_test.cpp
  viewpoint_markers_test.cpp
  viewpoints_file_test.cpp
  worker_pool_test.cpp
)
target_compile_definitions(nextview_planner_unit_tests PRIVATE
  NEXTVIEW_PLANNER_TEST_DB="${CMAKE_BINARY_DIR}/planner-test-db"
  NEXTVIEW_WORLD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data/world")
target_link_libraries(nextview_planner_unit_tests PRIVATE nextview_planner_core nextview_world GTest::gtest_main
  nextview_warnings)
gtest_discover_tests(nextview_planner_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
