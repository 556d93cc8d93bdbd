# The Foxglove WebSocket protocol server, no DDS in it: websocketpp on standalone asio and
# nlohmann-json (header-only Debian packages, as ROS's foxglove_bridge uses them). Compiled as
# C++17 because websocketpp 0.8.2 does not compile as C++20 (template-id constructors in
# logger/basic.hpp); its headers are plain C++17 and the object code links with the C++20 rest
# (one compiler, one ABI). websocketpp and the JSON types stay inside the .cpp files.
find_package(websocketpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
add_library(nextview_foxglove_ws STATIC client_queue.cpp client_queue.hpp protocol.cpp protocol.hpp ws_server.cpp
  ws_server.hpp)
set_target_properties(nextview_foxglove_ws PROPERTIES CXX_STANDARD 17)
target_include_directories(nextview_foxglove_ws PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_foxglove_ws PUBLIC Threads::Threads
  PRIVATE websocketpp::websocketpp nlohmann_json::nlohmann_json nextview_warnings)

# The component: every DDS topic of a known type to Foxglove (tap -> server).
add_library(nextview_foxglove_bridge STATIC bridge.cpp bridge.hpp)
target_include_directories(nextview_foxglove_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_foxglove_bridge PUBLIC nextview_foxglove_ws nextview_component nextview_world
  PRIVATE nextview_topic_tap nextview_msg_convert nextview_warnings)
