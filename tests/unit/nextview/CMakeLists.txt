# The app layer's configuration profiles (deploy/config/), no DDS.
add_executable(nextview_app_unit_tests profiles_test.cpp)
target_compile_definitions(nextview_app_unit_tests PRIVATE NEXTVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(nextview_app_unit_tests PRIVATE nextview_profiles GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_app_unit_tests DISCOVERY_TIMEOUT 60)
