# Component tests: real DDS domains, each test on its own domain id and topic names.
add_executable(nextview_dds_tests dds_round_trip_test.cpp dds_runtime_test.cpp)
target_link_libraries(nextview_dds_tests PRIVATE nextview_dds nextview_test_support GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(nextview_cli_tests cli_test.cpp)
target_compile_definitions(nextview_cli_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>")
target_link_libraries(nextview_cli_tests PRIVATE nextview_dds nextview_test_support GTest::gtest_main nextview_warnings)
add_dependencies(nextview_cli_tests nextview)
gtest_discover_tests(nextview_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(nextview_recorder_tests recorder_test.cpp)
target_compile_definitions(nextview_recorder_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>"
  NODE_BINARY="${NODE}" JS_DIR="${PROJECT_SOURCE_DIR}/tests/interop/js")
target_link_libraries(nextview_recorder_tests PRIVATE nextview_dds nextview_mcap nextview_test_support GTest::gtest_main
  nextview_warnings)
add_dependencies(nextview_recorder_tests nextview)
gtest_discover_tests(nextview_recorder_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
