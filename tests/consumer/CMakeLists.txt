# A project outside tiled_ecm that uses it, as a user's would (run by
# tests/tools/consumer_test.py): against an install tree with find_package, or
# with add_subdirectory and TECM_IO_ONLY.  Its own code is built with
# -Werror and has a double-to-int conversion that tiled_ecm's -Wconversion
# would flag, and its own src/status.h on its include path, which tiled_ecm's
# headers must not pick up for theirs.
cmake_minimum_required(VERSION 3.25)
project(tecm_consumer LANGUAGES CXX)

set(CONSUMER_MODE package CACHE STRING "package (find_package) or subdirectory (add_subdirectory)")
set(CONSUMER_CORE OFF CACHE BOOL "Also build build_scene against tiled_ecm::core")
if(CONSUMER_MODE STREQUAL "subdirectory")
  set(TECM_IO_ONLY ON)
  add_subdirectory(${TECM_SOURCE_DIR} tiled_ecm)
elseif(CONSUMER_CORE)
  find_package(tiled_ecm 0.1 CONFIG REQUIRED COMPONENTS io core)
else()
  find_package(tiled_ecm 0.1 CONFIG REQUIRED COMPONENTS io)
endif()

add_executable(read_file read_file.cpp narrowing.cpp)
target_include_directories(read_file PRIVATE include)
target_compile_options(read_file PRIVATE -Werror)
target_link_libraries(read_file PRIVATE tiled_ecm::io)

if(CONSUMER_CORE)
  add_executable(build_scene build_scene.cpp)
  target_compile_options(build_scene PRIVATE -Werror)
  target_link_libraries(build_scene PRIVATE tiled_ecm::core)
endif()
