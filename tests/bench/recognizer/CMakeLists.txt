# bench_recognizer: median time per stereo frame, by stage, against bare SIFT.
add_executable(bench_recognizer bench_recognizer.cpp)
target_link_libraries(bench_recognizer PRIVATE nextview_recognizer nextview_sim_opencv nextview_warnings)
