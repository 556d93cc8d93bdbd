# The world section and viewpoints files; tests/data/world holds a hand-written file.
add_executable(nextview_world_tests world_test.cpp)
target_link_libraries(nextview_world_tests PRIVATE nextview_world GTest::gtest_main nextview_warnings)
target_compile_definitions(nextview_world_tests PRIVATE NEXTVIEW_WORLD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data/world")
gtest_discover_tests(nextview_world_tests DISCOVERY_TIMEOUT 60)
