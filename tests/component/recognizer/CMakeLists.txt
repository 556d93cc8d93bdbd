# The recognizer node over real DDS domains 190-192; a small database (kitchen-fig4's
# classes) cached in the build tree.
add_executable(nextview_recognizer_node_tests recognizer_node_test.cpp)
target_compile_definitions(nextview_recognizer_node_tests PRIVATE
  NEXTVIEW_RECOGNIZER_TEST_CACHE="${CMAKE_CURRENT_BINARY_DIR}/recognizer-test-db")
target_link_libraries(nextview_recognizer_node_tests PRIVATE nextview_recognizer_node nextview_test_support
  GTest::gtest_main nextview_warnings)
target_include_directories(nextview_recognizer_node_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component)
gtest_discover_tests(nextview_recognizer_node_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RESOURCE_LOCK recognizer_test_db)
