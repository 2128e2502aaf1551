cmake_minimum_required(VERSION 3.25)
project(tiled_ecm VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Parallel tiled Explicit Corridor Map builder")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Tests and benchmarks are on by default only when this is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(tecm_top_level ON)
else()
  set(tecm_top_level OFF)
endif()
# Release unless told otherwise (a project that adds this one chooses its own).
if(tecm_top_level AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(TECM_BUILD_TESTS "Build the GoogleTest suite" ${tecm_top_level})
option(TECM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${tecm_top_level})
option(TECM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TECM_LIBFUZZER "Instrument for libFuzzer (clang) and build tests/fuzz as libFuzzer binaries" OFF)
# A project that only reads and writes .ecm.h5 files (add_subdirectory) sets
# this: only tiled_ecm::io is built, and only HDF5, fmt and oneTBB are needed.
option(TECM_IO_ONLY "Build only tiled_ecm::io, the .ecm.h5 reader and writer library" OFF)
if(TECM_IO_ONLY)
  set(TECM_BUILD_TESTS OFF)
  set(TECM_BUILD_BENCHMARKS OFF)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TecmDependencies)
include(TecmWarnings)

include(GNUInstallDirs)

# Every header is included as "tiled_ecm/<dir>/<file>.h", in this tree as in an
# install (include/tiled_ecm/...): build/include/tiled_ecm/<dir> links to the
# source directory, and build/include is the only include path a target using
# ours is given.
set(TECM_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${TECM_INCLUDE_DIR}/tiled_ecm)
foreach(dir src io backends tiler merge query import mpi)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${TECM_INCLUDE_DIR}/tiled_ecm/${dir} SYMBOLIC)
endforeach()

# The binary lands at build/tiled_ecm, as the README promises (only when this
# is the top-level project: a consumer's own layout is its own).
if(tecm_top_level)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()

if(TECM_IO_ONLY)
  add_subdirectory(io)
  include(TecmInstall)
  return()
endif()

add_subdirectory(src)
add_subdirectory(io)
add_subdirectory(backends)
add_subdirectory(tiler)
add_subdirectory(merge)
add_subdirectory(src/pipeline)
add_subdirectory(src/gen)
add_subdirectory(src/check)
add_subdirectory(src/render)
add_subdirectory(query)
add_subdirectory(import)
# The Python module loads into /usr/bin/python3, which has no sanitizer runtime.
if(NOT TECM_SANITIZE AND NOT TECM_LIBFUZZER)
  add_subdirectory(python)
endif()
add_subdirectory(src/cli)
# tiled_ecm_mpi where MPI is installed (scripts/deps.sh installs OpenMPI); not
# in sanitizer builds, whose runtime MPI's libraries were not built with.
option(TECM_MPI "Build tiled_ecm_mpi, the build over MPI ranks, where MPI is found" ON)
if(TECM_MPI AND NOT TECM_SANITIZE AND NOT TECM_LIBFUZZER)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    add_subdirectory(mpi)
  else()
    message(STATUS "tiled_ecm: MPI not found: tiled_ecm_mpi is not built (Debian: libopenmpi-dev)")
  endif()
endif()
add_subdirectory(docs/examples)
include(TecmInstall)

if(TECM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TECM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
