# Topic types <-> estimation values (validating decode), shared by every node.
add_library(nextview_msg_convert STATIC msg_convert.cpp msg_convert.hpp marker_msgs.cpp marker_msgs.hpp)
target_include_directories(nextview_msg_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_msg_convert PUBLIC nextview_estimation nextview_idl PRIVATE nextview_warnings)
