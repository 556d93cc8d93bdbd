set(msg_fields ${CMAKE_CURRENT_BINARY_DIR}/msg_fields.hpp)
set(msg_files)
foreach(t IN LISTS NEXTVIEW_IDL_TYPES)
  string(REPLACE "/" "/msg/" path ${t})
  list(APPEND msg_files ${PROJECT_SOURCE_DIR}/idl/${path}.msg)
endforeach()
string(REPLACE ";" "|" types_arg "${NEXTVIEW_IDL_TYPES}")
add_custom_command(OUTPUT ${msg_fields}
  COMMAND ${CMAKE_COMMAND} "-DNEXTVIEW_IDL_TYPES=${types_arg}" -DIDL_SOURCE_DIR=${PROJECT_SOURCE_DIR}/idl
          -DOUTPUT=${msg_fields} -P ${CMAKE_CURRENT_SOURCE_DIR}/GenerateMsgFields.cmake
  DEPENDS ${msg_files} ${CMAKE_CURRENT_SOURCE_DIR}/GenerateMsgFields.cmake
  COMMENT "msg_fields.hpp from the .msg files"
  VERBATIM)
add_custom_target(nextview_msg_fields DEPENDS ${msg_fields})

# Helpers for tests: field visitors over every message type, seeded fill, JSON, processes.
add_library(nextview_test_support INTERFACE)
target_include_directories(nextview_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(nextview_test_support INTERFACE nextview_idl)
add_dependencies(nextview_test_support nextview_msg_fields)
