# The planner node over real DDS domains 160-169 (in-process); the unit tests' small database.
find_package(octomap REQUIRED)
add_executable(nextview_planner_tests planner_node_test.cpp octomap_occupancy_test.cpp)
target_compile_definitions(nextview_planner_tests PRIVATE
  NEXTVIEW_PLANNER_TEST_DB="${CMAKE_BINARY_DIR}/planner-test-db")
target_include_directories(nextview_planner_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component
  ${PROJECT_SOURCE_DIR}/tests/unit/planner)
target_include_directories(nextview_planner_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(nextview_planner_tests PRIVATE nextview_planner ${OCTOMAP_LIBRARIES} GTest::gtest_main
  nextview_warnings)
gtest_discover_tests(nextview_planner_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
