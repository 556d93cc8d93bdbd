add_subdirectory(unit/estimation)
add_subdirectory(bench)
