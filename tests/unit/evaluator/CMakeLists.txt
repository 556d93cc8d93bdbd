add_executable(nextview_evaluator_tests metrics_test.cpp targets_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/sim/test_database.cpp)
target_link_libraries(nextview_evaluator_tests PRIVATE nextview_evaluator GTest::gtest_main nextview_warnings)
target_include_directories(nextview_evaluator_tests PRIVATE ${PROJECT_SOURCE_DIR})
# Shares the sim tests' small database (same cache folder).
target_compile_definitions(nextview_evaluator_tests PRIVATE
  NEXTVIEW_SIM_TEST_CACHE="${PROJECT_BINARY_DIR}/tests/unit/sim/test-db")
gtest_discover_tests(nextview_evaluator_tests DISCOVERY_TIMEOUT 60)
