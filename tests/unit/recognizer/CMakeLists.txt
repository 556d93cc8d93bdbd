# Unit tests of the recognizer's core on the default 100-class database (cached in
# sim::DefaultDatabaseDir()); the quality-bar test renders 100 random views (about a minute).
add_executable(nextview_recognizer_tests recognizer_test.cpp)
target_link_libraries(nextview_recognizer_tests PRIVATE nextview_recognizer GTest::gtest_main nextview_warnings)
# One at a time: the first to run learns the feature model (~45 s) and builds the FLANN index into
# the shared database cache; the others then load them.
gtest_discover_tests(nextview_recognizer_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RESOURCE_LOCK recognizer_model_cache)

# Recognize's stages alone on synthetic input (milliseconds: no database, no rendering).
add_executable(nextview_recognizer_stage_tests stages_test.cpp)
target_link_libraries(nextview_recognizer_stage_tests PRIVATE nextview_recognizer nextview_sim_opencv GTest::gtest_main
  nextview_warnings)
gtest_discover_tests(nextview_recognizer_stage_tests TEST_PREFIX "RecognizerStages." DISCOVERY_TIMEOUT 60)

# One-off tool: runs the calibration and writes components/recognizer/data/ (not a test).
add_executable(recognizer_calibrate calibrate_main.cpp)
target_link_libraries(recognizer_calibrate PRIVATE nextview_recognizer nextview_warnings)

# One-off tool: what the recognizer finds of an evaluation's scenes from every viewpoint (not a test).
add_executable(recognizer_eval_views eval_views_main.cpp)
target_link_libraries(recognizer_eval_views PRIVATE nextview_recognizer nextview_world nextview_warnings)
