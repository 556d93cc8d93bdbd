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

# The camera component: in-process over real DDS domains 171-176, plus the
# `nextview run camera` start-up failure; a small database cached in the build tree.
add_executable(nextview_camera_tests camera_test.cpp)
target_compile_definitions(nextview_camera_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>"
  NEXTVIEW_CAMERA_TEST_CACHE="${CMAKE_CURRENT_BINARY_DIR}/camera-test-db")
target_link_libraries(nextview_camera_tests PRIVATE nextview_camera nextview_sim_opencv nextview_test_support
  GTest::gtest_main nextview_warnings)
target_include_directories(nextview_camera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(nextview_camera_tests nextview)
gtest_discover_tests(nextview_camera_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The robot simulator: in-process over real DDS domains 184-188, plus `nextview run robot_sim`
# with a bad option (domain 189).
add_executable(nextview_robot_sim_tests robot_sim_test.cpp)
target_compile_definitions(nextview_robot_sim_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>")
target_link_libraries(nextview_robot_sim_tests PRIVATE nextview_robot_sim_node nextview_test_support GTest::gtest_main
  nextview_warnings)
target_include_directories(nextview_robot_sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(nextview_robot_sim_tests nextview)
gtest_discover_tests(nextview_robot_sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_subdirectory(recognizer)
add_subdirectory(scene_model)
add_subdirectory(planner)

# The perception loop end to end: separate processes, recording, replay, eval.
add_executable(nextview_loop_tests loop_test.cpp)
target_compile_definitions(nextview_loop_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>"
  NODE_BINARY="${NODE}" JS_DIR="${PROJECT_SOURCE_DIR}/tests/interop/js")
target_link_libraries(nextview_loop_tests PRIVATE nextview_dds nextview_mcap nextview_test_support GTest::gtest_main
    nextview_warnings)
add_dependencies(nextview_loop_tests nextview)
# One lock: ctest runs each test in a process of its own, and every Loop test's suite set-up
# starts the same demo on domain 177; two at once would talk to each other.
gtest_discover_tests(nextview_loop_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 RESOURCE_LOCK nextview_loop_domain)

# Camera poses from camera/pose or /tf and /tf_static, on domains 207-209.
add_executable(nextview_camera_pose_input_tests camera_pose_input_test.cpp)
target_link_libraries(nextview_camera_pose_input_tests PRIVATE nextview_camera_pose_input nextview_msg_convert
  GTest::gtest_main nextview_warnings)
target_include_directories(nextview_camera_pose_input_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(nextview_camera_pose_input_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
