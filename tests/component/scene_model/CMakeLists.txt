# The scene_model node over real DDS domains 224-227, 229 and 132 (Fast DDS allows up to 232): in-process rigs and,
# for the restart after SIGKILL, the node in a child process (nextview_scene_model_runner).
find_package(octomap REQUIRED)

add_executable(nextview_scene_model_runner scene_model_runner.cpp)
target_link_libraries(nextview_scene_model_runner PRIVATE nextview_scene_model nextview_warnings)

add_executable(nextview_scene_model_tests scene_model_test.cpp)
target_compile_definitions(nextview_scene_model_tests PRIVATE
  SCENE_MODEL_RUNNER="$<TARGET_FILE:nextview_scene_model_runner>")
target_include_directories(nextview_scene_model_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/component
  ${PROJECT_SOURCE_DIR}/tests/unit/scene_model)
target_include_directories(nextview_scene_model_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(nextview_scene_model_tests PRIVATE nextview_scene_model nextview_msg_convert nextview_sim
  nextview_test_support ${OCTOMAP_LIBRARIES} GTest::gtest_main nextview_warnings)
add_dependencies(nextview_scene_model_tests nextview_scene_model_runner)
gtest_discover_tests(nextview_scene_model_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)
