# Node.js runs the independent decoders (Foxglove's readers) in tests/interop/js.
find_program(NODE node REQUIRED)

add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(component)
add_subdirectory(interop)
add_subdirectory(deploy)
add_subdirectory(bench)
add_subdirectory(style)
