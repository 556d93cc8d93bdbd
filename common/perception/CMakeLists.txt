# Perception models shared by the recognizer and the planner: the measurement model and
# feature visibility. Pure C++ over Eigen; no OpenCV, no DDS.
add_library(nextview_perception STATIC measurement_model.cpp measurement_model.hpp visibility.cpp visibility.hpp)
target_include_directories(nextview_perception PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_perception PUBLIC nextview_sim nextview_estimation yaml-cpp PRIVATE nextview_warnings)
