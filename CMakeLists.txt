cmake_minimum_required(VERSION 3.25)
project(tiled_ecm VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Parallel tiled Explicit Corridor Map builder")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests and benchmarks are on by default only when this is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(tecm_top_level ON)
else()
  set(tecm_top_level OFF)
endif()
option(TECM_BUILD_TESTS "Build the GoogleTest suite" ${tecm_top_level})
option(TECM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${tecm_top_level})
option(TECM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TECM_LIBFUZZER "Instrument for libFuzzer (clang) and build tests/fuzz as libFuzzer binaries" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TecmDependencies)
include(TecmWarnings)

# The binary lands at build/tiled_ecm, as the README promises.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_subdirectory(src)
add_subdirectory(io)
add_subdirectory(backends)
add_subdirectory(tiler)
add_subdirectory(merge)
add_subdirectory(src/gen)
add_subdirectory(src/check)
add_subdirectory(src/render)
add_subdirectory(src/cli)
add_subdirectory(docs/examples)

if(TECM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TECM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
