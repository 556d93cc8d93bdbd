# The tree's C++ sources are formatted with its own .clang-format (Debian's clang-format).
find_program(CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)
add_test(NAME style.clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${PROJECT_SOURCE_DIR}
                                         ${CLANG_FORMAT})
