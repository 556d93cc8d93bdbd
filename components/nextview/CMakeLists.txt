# The configuration profiles, deploy/config/<name>.yaml, compiled in so an installed binary has
# them: read from those files (re-read whenever one changes), not copied.
set(nextview_profile_names explore paper)
set(profiles_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_profiles.cpp)
set(NEXTVIEW_PROFILE_ENTRIES "")
foreach(name ${nextview_profile_names})
  set(profile_yaml ${PROJECT_SOURCE_DIR}/deploy/config/${name}.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${profile_yaml})
  file(READ ${profile_yaml} profile_text)
  string(FIND "${profile_text}" ")nextview_yaml\"" delimiter_at)
  if(NOT delimiter_at EQUAL -1)
    message(FATAL_ERROR "${profile_yaml} holds the raw-string delimiter )nextview_yaml\"")
  endif()
  string(APPEND NEXTVIEW_PROFILE_ENTRIES
    "      {\"${name}\", \"deploy/config/${name}.yaml\", R\"nextview_yaml(${profile_text})nextview_yaml\"},\n")
endforeach()
file(CONFIGURE OUTPUT ${profiles_cpp} @ONLY CONTENT
"// Generated from deploy/config/*.yaml by components/nextview/CMakeLists.txt.
#include \"components/nextview/profiles.hpp\"
namespace nextview::app {
const std::vector<Profile>& Profiles() {
  static const std::vector<Profile> profiles{
@NEXTVIEW_PROFILE_ENTRIES@  };
  return profiles;
}
}  // namespace nextview::app
")

add_library(nextview_profiles STATIC profiles.cpp profiles.hpp ${profiles_cpp})
target_include_directories(nextview_profiles PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_profiles PUBLIC nextview_config PRIVATE nextview_warnings)

add_library(nextview_app STATIC children.cpp children.hpp demo.cpp demo.hpp episode.cpp episode.hpp eval.cpp eval.hpp
  eval_records.cpp eval_records.hpp eval_report.cpp eval_report.hpp eval_settings.cpp eval_settings.hpp
  launch.cpp launch.hpp registry.cpp registry.hpp)
target_include_directories(nextview_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nextview_app PUBLIC nextview_component nextview_diagnostics nextview_recorder nextview_camera
  nextview_evaluator nextview_msg_convert nextview_recognizer_node nextview_robot_sim_node nextview_scene_model nextview_planner
  nextview_foxglove_bridge
  nextview_profiles nextview_world PRIVATE nextview_warnings)

add_executable(nextview main.cpp)
target_link_libraries(nextview PRIVATE nextview_app CLI11::CLI11 nextview_warnings)
