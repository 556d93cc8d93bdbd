# Writes msg_fields.hpp: for every message type, ForEachField(msg, f) calling f("name", msg.name())
# for each field in the order of its .msg file. Field names come from the .msg files (the ROS 2
# definitions), accessors from the fastddsgen code (built from the .idl): a field missing in
# either fails to compile, and a different order fails the wire tests.
# Usage: cmake -DNEXTVIEW_IDL_TYPES=a/B|c/D -DIDL_SOURCE_DIR=... -DOUTPUT=... -P GenerateMsgFields.cmake
string(REPLACE "|" ";" NEXTVIEW_IDL_TYPES "${NEXTVIEW_IDL_TYPES}")
set(decls "")
set(defs "")
foreach(t IN LISTS NEXTVIEW_IDL_TYPES)
  string(REPLACE "/" ";" parts ${t})
  list(GET parts 0 pkg)
  list(GET parts 1 name)
  set(cxx "${pkg}::msg::${name}")
  file(STRINGS ${IDL_SOURCE_DIR}/${pkg}/msg/${name}.msg lines)
  set(body "")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "#.*$" "" line "${line}")
    string(STRIP "${line}" line)
    if(line STREQUAL "" OR line MATCHES "=")
      continue()
    endif()
    string(REGEX MATCH "^[^ \t]+[ \t]+([A-Za-z0-9_]+)" _ "${line}")
    string(APPEND body "  f(\"${CMAKE_MATCH_1}\", m.${CMAKE_MATCH_1}());\n")
  endforeach()
  if(body STREQUAL "")
    # A message without fields (std_msgs/Empty: its IDL member is only a placeholder).
    set(body "  (void)m;\n  (void)f;\n")
  endif()
  string(APPEND decls "template <class F> void ForEachField(${cxx}& m, F&& f);\n")
  string(APPEND defs "template <class F> void ForEachField(${cxx}& m, F&& f) {\n${body}}\n")
  string(APPEND names "  \"${pkg}/msg/${name}\",\n")
endforeach()
file(WRITE ${OUTPUT}.tmp "// Generated from idl/*/msg/*.msg by tests/support/GenerateMsgFields.cmake.
#pragma once
#include \"nextview_idl/all_types.hpp\"
namespace nextview::test {
${decls}
${defs}
}  // namespace nextview::test
")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
