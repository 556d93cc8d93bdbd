add_library(nextview_component STATIC
  component.hpp
  runner.cpp runner.hpp
  status.cpp status.hpp)
target_include_directories(nextview_component PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_component PUBLIC nextview_dds nextview_log Threads::Threads PRIVATE nextview_warnings)
