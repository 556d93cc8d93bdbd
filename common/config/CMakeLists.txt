add_library(nextview_config STATIC config.cpp config.hpp section.hpp viewpoint_id.hpp)
target_include_directories(nextview_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_config PUBLIC yaml-cpp PRIVATE nextview_warnings)
