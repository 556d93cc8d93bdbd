cmake_minimum_required(VERSION 3.25)
project(nextview VERSION 0.1.0 DESCRIPTION "Active perception on Fast DDS" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Every executable lands in the build root, so `build/nextview` is the one program to run.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

option(NEXTVIEW_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(NEXTVIEW_BUILD_TESTS "Build the tests and benchmarks" ON)

# Warnings for the project's own code; generated code does not link this.
add_library(nextview_warnings INTERFACE)
target_compile_options(nextview_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
if(NEXTVIEW_WERROR)
  target_compile_options(nextview_warnings INTERFACE -Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# Dependency direction: common <- idl <- components <- tests (see README, "Layout").
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(components)

if(NEXTVIEW_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
