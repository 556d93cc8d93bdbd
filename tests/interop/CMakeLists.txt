# Compatibility checked by code nobody here wrote.

# 1. ROS 2 wire format: our CDR bytes decoded by Foxglove's ROS 2 reader
#    (@foxglove/rosmsg2-serialization) with ROS 2's own message definitions.
add_executable(wire_fixture wire_fixture.cpp)
target_link_libraries(wire_fixture PRIVATE nextview_test_support nextview_warnings)
add_test(NAME wire.write_fixtures COMMAND wire_fixture ${CMAKE_CURRENT_BINARY_DIR}/wire_fixtures)
set_tests_properties(wire.write_fixtures PROPERTIES FIXTURES_SETUP wire_fixtures)
add_test(NAME wire.foxglove_rosmsg2_decodes_every_type
  COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/js/wire_check.mjs ${CMAKE_CURRENT_BINARY_DIR}/wire_fixtures
          ${PROJECT_SOURCE_DIR}/idl)
set_tests_properties(wire.foxglove_rosmsg2_decodes_every_type PROPERTIES FIXTURES_REQUIRED wire_fixtures)

# 2. A second DDS implementation: Cyclone DDS reads and writes sensor_msgs/Image with us.
add_subdirectory(cyclone)
add_executable(nextview_cyclone_interop_tests cyclone_interop_test.cpp)
target_compile_definitions(nextview_cyclone_interop_tests PRIVATE CYCLONE_PEER="$<TARGET_FILE:cyclone_image_peer>")
target_link_libraries(nextview_cyclone_interop_tests PRIVATE nextview_dds nextview_test_support GTest::gtest_main
  nextview_warnings)
add_dependencies(nextview_cyclone_interop_tests cyclone_image_peer)
gtest_discover_tests(nextview_cyclone_interop_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# 3. A robot on Cyclone DDS: the peer alone (its moves, as our Fast DDS endpoints see them),
#    then the whole loop with the camera on it (a whole demo: half a minute on an idle machine, minutes on a
#    busy one; so alone).
add_executable(nextview_cyclone_robot_tests cyclone_robot_test.cpp)
target_compile_definitions(nextview_cyclone_robot_tests PRIVATE ROBOT_PEER="$<TARGET_FILE:cyclone_robot_peer>")
target_include_directories(nextview_cyclone_robot_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component)
target_link_libraries(nextview_cyclone_robot_tests PRIVATE nextview_dds nextview_test_support Eigen3::Eigen
  GTest::gtest_main nextview_warnings)
add_dependencies(nextview_cyclone_robot_tests cyclone_robot_peer)
gtest_discover_tests(nextview_cyclone_robot_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

add_executable(nextview_cyclone_robot_loop_tests cyclone_robot_loop_test.cpp)
target_compile_definitions(nextview_cyclone_robot_loop_tests PRIVATE
  ROBOT_PEER="$<TARGET_FILE:cyclone_robot_peer>" NEXTVIEW_BINARY="$<TARGET_FILE:nextview>")
target_include_directories(nextview_cyclone_robot_loop_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component)
target_link_libraries(nextview_cyclone_robot_loop_tests PRIVATE nextview_dds nextview_world nextview_test_support
  GTest::gtest_main nextview_warnings)
add_dependencies(nextview_cyclone_robot_loop_tests cyclone_robot_peer nextview)
gtest_discover_tests(nextview_cyclone_robot_loop_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# 4. Foxglove's WebSocket client (@foxglove/ws-protocol) watching the live view: the whole demo
#    decoded, a stalled client, bad frames, client publishing (a whole demo inside: alone).
add_executable(nextview_foxglove_bridge_tests foxglove_bridge_test.cpp)
target_compile_definitions(nextview_foxglove_bridge_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>"
  NODE_BINARY="${NODE}" FOXGLOVE_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/js/foxglove_check.mjs"
  FOXGLOVE_LAYOUT="${PROJECT_SOURCE_DIR}/deploy/foxglove/nextview.json")
target_include_directories(nextview_foxglove_bridge_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component)
target_link_libraries(nextview_foxglove_bridge_tests PRIVATE nextview_dds nextview_component nextview_test_support
  GTest::gtest_main nextview_warnings)
add_dependencies(nextview_foxglove_bridge_tests nextview)
gtest_discover_tests(nextview_foxglove_bridge_tests TEST_FILTER "*WholeDemo*" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
gtest_discover_tests(nextview_foxglove_bridge_tests TEST_FILTER "-*WholeDemo*" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 120)
