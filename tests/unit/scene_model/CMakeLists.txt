# Unit tests of the scene-model server's core: no DDS.
add_executable(nextview_scene_model_unit_tests registration_test.cpp server_test.cpp visualization_test.cpp fixtures.hpp)
target_link_libraries(nextview_scene_model_unit_tests PRIVATE nextview_scene_model_core nextview_sim GTest::gtest_main
  nextview_warnings)
gtest_discover_tests(nextview_scene_model_unit_tests DISCOVERY_TIMEOUT 60)
