add_executable(nextview_common_tests common/config_test.cpp common/msg_convert_test.cpp common/status_test.cpp
  common/topic_names_test.cpp)
target_link_libraries(nextview_common_tests PRIVATE nextview_component nextview_msg_convert GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_common_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(estimation)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(evaluator)

add_executable(nextview_recorder_unit_tests recorder/mcap_test.cpp)
target_link_libraries(nextview_recorder_unit_tests PRIVATE nextview_mcap GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_recorder_unit_tests DISCOVERY_TIMEOUT 60)

foreach(component recognizer scene_model planner)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
