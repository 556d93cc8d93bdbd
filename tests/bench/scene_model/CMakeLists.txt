# Benchmark of the scene-model server: update latency (core, DDS), OctoMap
# insertion and memory. Run by hand, not registered with ctest.
add_executable(bench_scene_model bench_scene_model.cpp)
target_include_directories(bench_scene_model PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/scene_model
  ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(bench_scene_model PRIVATE nextview_scene_model nextview_msg_convert nextview_sim
  nextview_warnings)
target_compile_definitions(bench_scene_model PRIVATE NEXTVIEW_SCENE_MODEL_BENCH_DB="${PROJECT_BINARY_DIR}/scene-model-bench-db"
  NEXTVIEW_SCENE_MODEL_RUNNER="$<TARGET_FILE:nextview_scene_model_runner>")
add_dependencies(bench_scene_model nextview_scene_model_runner)
