# Benchmarks mirror the source folders.  Each doubles as a CTest smoke test
# (label "bench") with a tiny input and minimum time.
function(tecm_benchmark name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endfunction()

tecm_benchmark(pri_reader_bench io/pri_reader_bench.cpp tecm::io tecm::gen)

if(TECM_BUILD_TESTS)
  add_test(NAME bench.pri_reader
           COMMAND pri_reader_bench --segments=20000 --benchmark_min_time=0.01)
  set_tests_properties(bench.pri_reader PROPERTIES LABELS "bench")
endif()

add_executable(edge_stream io/edge_stream.cpp)
target_link_libraries(edge_stream PRIVATE tecm::h5 tecm::core)
set_target_properties(edge_stream PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)

tecm_benchmark(build_stages src/build_stages.cpp tecm::pipeline tecm::h5 tecm::gen Boost::headers)
if(TECM_BUILD_TESTS)
  add_test(NAME bench.build_stages COMMAND build_stages 5000)
  set_tests_properties(bench.build_stages PROPERTIES LABELS "bench")
endif()

tecm_benchmark(bare_voronoi src/bare_voronoi.cpp tecm::io tecm::core Boost::headers)
tecm_benchmark(boost_windows src/boost_windows.cpp tecm::io tecm::core Boost::headers)
if(TECM_BUILD_TESTS)
  add_test(NAME bench.boost_windows COMMAND boost_windows ${PROJECT_SOURCE_DIR}/data/default.pri 3)
  set_tests_properties(bench.boost_windows PROPERTIES LABELS "bench")
endif()

tecm_benchmark(normalize_bench src/normalize_bench.cpp tecm::core tecm::gen)
if(TECM_BUILD_TESTS)
  add_test(NAME bench.normalize COMMAND normalize_bench city 200)
  set_tests_properties(bench.normalize PROPERTIES LABELS "bench")
endif()

# Detour beside the ECM's path queries (benchmarks/path_queries.sh), where
# Debian's librecast-dev is installed.
find_path(TECM_RECAST_INCLUDE recastnavigation/Recast.h)
find_library(TECM_RECAST_LIB Recast)
find_library(TECM_DETOUR_LIB Detour)
if(TECM_RECAST_INCLUDE AND TECM_RECAST_LIB AND TECM_DETOUR_LIB)
  add_executable(detour_paths src/detour_paths.cpp)
  target_include_directories(detour_paths SYSTEM PRIVATE ${TECM_RECAST_INCLUDE})
  target_link_libraries(detour_paths PRIVATE tecm::h5 tecm::core ${TECM_DETOUR_LIB} ${TECM_RECAST_LIB} Threads::Threads)
  set_target_properties(detour_paths PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
  if(TECM_BUILD_TESTS)
    add_test(NAME bench.detour_paths COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/detour_smoke.sh
                                             $<TARGET_FILE:tiled_ecm> $<TARGET_FILE:detour_paths>)
    set_tests_properties(bench.detour_paths PROPERTIES LABELS "bench")
  endif()
endif()

# Tile-by-tile route queries against the joined file on a small city: the
# script fails where an outcome or a length differs.
if(TECM_BUILD_TESTS)
  add_test(NAME bench.tile_queries COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tile_queries.sh ${PROJECT_BINARY_DIR}
                                           2000 64 20 60 2)
  set_tests_properties(bench.tile_queries PROPERTIES LABELS "bench")
endif()
