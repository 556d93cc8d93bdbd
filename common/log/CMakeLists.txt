add_library(nextview_log STATIC log.cpp log.hpp)
target_include_directories(nextview_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_log PUBLIC spdlog::spdlog nextview_config PRIVATE nextview_warnings)
