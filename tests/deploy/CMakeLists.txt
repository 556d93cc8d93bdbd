# Deployment: launch files, discovery server, DDS Security (domains 202-205), and
# the loop across three network-namespace hosts (needs root and iproute2; domain 206).
add_executable(nextview_deploy_tests deploy_test.cpp)
target_compile_definitions(nextview_deploy_tests PRIVATE NEXTVIEW_BINARY="$<TARGET_FILE:nextview>"
  NEXTVIEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(nextview_deploy_tests PRIVATE nextview_app nextview_test_support GTest::gtest_main nextview_warnings)
add_dependencies(nextview_deploy_tests nextview)
gtest_discover_tests(nextview_deploy_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

foreach(mode plain secure)
  add_test(NAME deploy.netns_loop_${mode}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_loop_test.sh $<TARGET_FILE:nextview> ${mode})
  # Alone: with another loop beside it on two cores, the secured hosts' first view can fail
  # to reach the recognizer at all (90 s without a measurement; a known weakness of the
  # secured start under load, not of the loop).
  set_tests_properties(deploy.netns_loop_${mode} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()
