# Evaluation against the simulated ground truth (metrics) and the report figures (Fig. 5).
# OpenCV stays inside plots.cpp.
add_library(nextview_evaluator STATIC metrics.cpp metrics.hpp plots.cpp plots.hpp statistics.cpp statistics.hpp targets.cpp targets.hpp)
target_include_directories(nextview_evaluator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_evaluator PUBLIC nextview_sim nextview_estimation PRIVATE nextview_sim_opencv fmt::fmt
  nextview_warnings)
