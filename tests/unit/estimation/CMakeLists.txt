# Unit tests of the estimation core.
add_executable(nextview_estimation_tests
  assignment_test.cpp
  association_test.cpp
  config_test.cpp
  entropy_test.cpp
  gaussian_test.cpp
  geometry_test.cpp
  pose_test.cpp
  reduction_test.cpp
  update_test.cpp
)
target_link_libraries(nextview_estimation_tests PRIVATE nextview_estimation GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_estimation_tests DISCOVERY_TIMEOUT 60)
