# Estimation core: pose and Gaussian-mixture math, Bayes update, reduction,
# data association, entropy. Pure C++ over Eigen; no DDS.
add_library(nextview_estimation STATIC
  assignment.cpp
  association.cpp
  config.cpp
  entropy.cpp
  errors.cpp
  gaussian.cpp
  geometry.cpp
  hypothesis.cpp
  pose.cpp
  reduction.cpp
  scene.cpp
  update.cpp
)
target_include_directories(nextview_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_estimation PUBLIC Eigen3::Eigen PRIVATE nextview_warnings)
