# The Foxglove WebSocket server: its queue policy and protocol codec alone, then the server
# over real sockets on 127.0.0.1 with websocketpp clients. The socket test includes websocketpp,
# so it is compiled as C++17, as the server is.
find_package(websocketpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
add_executable(nextview_foxglove_ws_unit_tests client_queue_test.cpp protocol_test.cpp ws_server_test.cpp)
set_source_files_properties(ws_server_test.cpp PROPERTIES COMPILE_OPTIONS -std=c++17)
target_link_libraries(nextview_foxglove_ws_unit_tests PRIVATE nextview_foxglove_ws websocketpp::websocketpp
  nlohmann_json::nlohmann_json GTest::gtest_main nextview_warnings)
gtest_discover_tests(nextview_foxglove_ws_unit_tests DISCOVERY_TIMEOUT 60)
