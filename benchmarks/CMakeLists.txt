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

tecm_benchmark(build_stages src/build_stages.cpp tecm::pipeline tecm::h5 tecm::gen Boost::headers)
if(TECM_BUILD_TESTS)
  add_test(NAME bench.build_stages COMMAND build_stages 5000)
  set_tests_properties(bench.build_stages PROPERTIES LABELS "bench")
endif()

tecm_benchmark(bare_voronoi src/bare_voronoi.cpp tecm::io tecm::core Boost::headers)

tecm_benchmark(normalize_bench src/normalize_bench.cpp tecm::core tecm::gen)
if(TECM_BUILD_TESTS)
  add_test(NAME bench.normalize COMMAND normalize_bench city 200)
  set_tests_properties(bench.normalize PROPERTIES LABELS "bench")
endif()
