# Unit tests of the robot simulator's motion core.
add_executable(nextview_robot_sim_unit_tests motion_test.cpp)
target_link_libraries(nextview_robot_sim_unit_tests PRIVATE nextview_robot_sim GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_robot_sim_unit_tests DISCOVERY_TIMEOUT 60)
