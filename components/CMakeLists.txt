add_subdirectory(diagnostics)
add_subdirectory(recorder)
add_subdirectory(camera)
add_subdirectory(nextview)
