# bench_foxglove_bridge: the live view's latency and rate, K Foxglove clients against a plain DDS
# reader in the same run. Run by hand, not registered with ctest. The client includes
# websocketpp, so foxglove_client.cpp is compiled as C++17, as the server is (websocketpp 0.8.2
# does not compile as C++20); its header is plain C++17.
find_package(websocketpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
add_executable(bench_foxglove_bridge bench_foxglove_bridge.cpp foxglove_client.cpp foxglove_client.hpp)
set_source_files_properties(foxglove_client.cpp PROPERTIES COMPILE_OPTIONS -std=c++17)
target_link_libraries(bench_foxglove_bridge PRIVATE nextview_foxglove_bridge nextview_component nextview_dds
  websocketpp::websocketpp nlohmann_json::nlohmann_json fmt::fmt nextview_warnings)
