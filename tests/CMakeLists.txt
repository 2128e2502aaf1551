# One test executable per component file, mirroring the source layout.
# Labels: unit (fast), slow, gpu (skips without an EGL device), cli, deps, bench.
include(GoogleTest)

function(tecm_test name source label)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${label}
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

tecm_test(geometry_test src/geometry_test.cpp unit tecm::core)
tecm_test(scene_test src/scene_test.cpp unit tecm::core)
tecm_test(grid_test src/grid_test.cpp unit tecm::core)
tecm_test(text_test src/text_test.cpp unit tecm::core)
tecm_test(multiprecision_test src/multiprecision_test.cpp unit tecm::core)
tecm_test(gen_test src/gen_test.cpp unit tecm::gen tecm::core)
tecm_test(normalize_test src/normalize_test.cpp unit tecm::io tecm::gen tecm::core)
tecm_test(snap_round_test src/snap_round_test.cpp unit tecm::core)
tecm_test(region_test src/region_test.cpp unit tecm::core)
tecm_test(exactness_test src/exactness_test.cpp unit tecm::check tecm::h5 tecm::pipeline tecm::io tecm::gen)
tecm_test(one_point_test backends/one_point_test.cpp unit tecm::backends)
tecm_test(validate_test backends/validate_test.cpp unit tecm::pipeline tecm::backends tecm::io tecm::gen)
tecm_test(medial_axis_test src/medial_axis_test.cpp unit tecm::pipeline tecm::tiler tecm::io tecm::gen)
tecm_test(ecm_h5_test io/ecm_h5_test.cpp unit tecm::h5 tecm::pipeline tecm::gen HDF5::HDF5)
tecm_test(tile_major_test io/tile_major_test.cpp unit tecm::check tecm::pipeline tecm::tiler tecm::h5 tecm::gen
          HDF5::HDF5)
tecm_test(ecm_edges_test io/ecm_edges_test.cpp unit tecm::pipeline tecm::h5 tecm::gen HDF5::HDF5)
tecm_test(distributed_test src/distributed_test.cpp unit tecm::pipeline tecm::merge tecm::tiler tecm::h5 tecm::gen)
tecm_test(checker_test src/checker_test.cpp unit tecm::check tecm::pipeline tecm::gen)
tecm_test(repair_test src/repair_test.cpp unit tecm::check tecm::h5 tecm::pipeline tecm::io tecm::gen)
tecm_test(query_test query/query_test.cpp unit tecm::query tecm::pipeline tecm::gen tecm::io HDF5::HDF5)
tecm_test(pri_reader_test io/pri_reader_test.cpp unit tecm::io tecm::gen)
tecm_test(pri_writer_test io/pri_writer_test.cpp unit tecm::io tecm::gen)
tecm_test(import_test import/import_test.cpp unit tecm::import tecm::check tecm::pipeline tecm::io tecm::gen)

tecm_test(cli_test cli/cli_test.cpp cli tecm::h5 tecm::io)
target_compile_definitions(cli_test PRIVATE TECM_BINARY="$<TARGET_FILE:tiled_ecm>"
                                            TECM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test tiled_ecm)

# Every third-party library of the design is found, links and works here.
tecm_test(deps_test deps/deps_test.cpp deps TBB::tbb embree HDF5::HDF5 OpenGL::EGL OpenGL::OpenGL
          PkgConfig::CAIRO Boost::headers GDAL::GDAL ${TECM_XXHASH_LIBRARY})
target_include_directories(deps_test PRIVATE ${TECM_XXHASH_INCLUDE_DIR})
tecm_test(deps_cgal_test deps/deps_cgal_test.cpp deps CGAL::CGAL ${TECM_GMP_LIBRARY} ${TECM_MPFR_LIBRARY})

tecm_test(inside_index_test tiler/inside_index_test.cpp unit tecm::tiler tecm::gen)
tecm_test(backends_test backends/backends_test.cpp unit tecm::check tecm::pipeline tecm::gen)
tecm_test(boost_compact_test backends/boost_compact_test.cpp unit tecm::backends tecm::tiler tecm::io tecm::gen)
tecm_test(boost_end_circles_test backends/boost_end_circles_test.cpp unit tecm::backends)
tecm_test(tiled_build_test tiler/tiled_build_test.cpp unit tecm::check tecm::pipeline tecm::tiler tecm::gen)
tecm_test(tile_cases_test tiler/tile_cases_test.cpp unit tecm::pipeline tecm::tiler tecm::io tecm::gen)
tecm_test(tile_fuzz_test tiler/tile_fuzz_test.cpp unit tecm::pipeline tecm::io tecm::gen)
tecm_test(sparse_tiles_test tiler/sparse_tiles_test.cpp unit tecm::pipeline tecm::tiler tecm::io tecm::gen)
tecm_test(merge_test merge/merge_test.cpp unit tecm::merge tecm::tiler tecm::backends tecm::core)
tecm_test(render_test render/render_test.cpp unit tecm::render tecm::h5 tecm::pipeline PkgConfig::CAIRO)
# The GPU backend, on Mesa's llvmpipe here and in CI (a real GPU where there is one).
tecm_test(gpu_test backends/gpu_test.cpp gpu tecm::check tecm::pipeline tecm::tiler tecm::gen)

# The Python side: --stats and tools/ecm_plot.py against the HDF5 file read with
# h5py, render's SVG parsed as XML.  Debian's python3 (python3-h5py,
# python3-matplotlib), never a virtualenv's.
set(TECM_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3 with python3-h5py and python3-matplotlib")
add_test(NAME tools_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/tools_test.py)
set_tests_properties(tools_test PROPERTIES LABELS cli
  ENVIRONMENT "TECM_BINARY=$<TARGET_FILE:tiled_ecm>;TECM_READ_EXAMPLE=$<TARGET_FILE:read_ecm_example>;TECM_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLCONFIGDIR=${PROJECT_BINARY_DIR}/mplconfig")

# Hostile input: corrupted files made with h5py, clobbering outputs, missing
# directories and hostile options against the binary (no signal, the
# documented exit code, nothing written).
add_test(NAME hostile_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/hostile_test.py)
set_tests_properties(hostile_test PROPERTIES LABELS cli ENVIRONMENT
                     "TECM_BINARY=$<TARGET_FILE:tiled_ecm>;TECM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# The batch command and the importers through the binary: reports read back,
# outputs with h5py (tests/tools/batch_test.py).
add_test(NAME batch_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/batch_test.py)
set_tests_properties(batch_test PROPERTIES LABELS cli ENVIRONMENT
                     "TECM_BINARY=$<TARGET_FILE:tiled_ecm>;TECM_SANITIZED=$<$<BOOL:${TECM_SANITIZE}>:1>")

# tiled_ecm_mpi over loopback (tests/tools/mpi_test.py): bitwise the
# one-process file, failures stop every rank.  Skipped where MPI is missing.
add_test(NAME mpi_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/mpi_test.py)
set_tests_properties(mpi_test PROPERTIES LABELS "mpi;cli" SKIP_RETURN_CODE 77 TIMEOUT 900 ENVIRONMENT
                     "TECM_BINARY=$<TARGET_FILE:tiled_ecm>;TECM_MPI_BINARY=$<$<TARGET_EXISTS:tiled_ecm_mpi>:$<TARGET_FILE:tiled_ecm_mpi>>")

# Includes run one way (cli -> pipeline -> {tiler, merge} -> backends -> core;
# io and core include neither) and lines fit in 120 columns; the script that
# says so catches a planted wrong include and a planted long line (a fixture tree).
add_test(NAME Sources.IncludesRunOneWayAndLinesFit
         COMMAND ${TECM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_sources.py ${PROJECT_SOURCE_DIR})
add_test(NAME Sources.APlantedWrongIncludeAndLongLineFail
         COMMAND ${TECM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_sources.py ${CMAKE_CURRENT_SOURCE_DIR}/tools/layers_fixture)
set_tests_properties(Sources.IncludesRunOneWayAndLinesFit Sources.APlantedWrongIncludeAndLongLineFail PROPERTIES
  LABELS unit)
set_tests_properties(Sources.APlantedWrongIncludeAndLongLineFail PROPERTIES
  PASS_REGULAR_EXPRESSION "io/reader.cpp:3: io includes \"tiler/tile_grid.h\".*src/core_file.h:5: core includes \"backends/backend.h\".*src/core_file.h:7: 1[0-9][0-9] columns.*3 problem\\(s\\)")

# The libFuzzer target for the .pri reader and normalization (tests/fuzz/):
# with TECM_LIBFUZZER (the `fuzz` preset, clang) it is a libFuzzer binary;
# otherwise it is linked with a driver and run over the seed corpus here.
if(TECM_LIBFUZZER)
  add_executable(pri_normalize_fuzz fuzz/pri_normalize_fuzz.cpp)
  target_link_options(pri_normalize_fuzz PRIVATE -fsanitize=fuzzer)
else()
  add_executable(pri_normalize_fuzz fuzz/pri_normalize_fuzz.cpp fuzz/driver.cpp)
  add_test(NAME fuzz.pri_normalize_corpus
           COMMAND pri_normalize_fuzz ${PROJECT_SOURCE_DIR}/tests/data ${PROJECT_SOURCE_DIR}/data
                   ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)
  set_tests_properties(fuzz.pri_normalize_corpus PROPERTIES LABELS unit)
endif()
target_link_libraries(pri_normalize_fuzz PRIVATE tecm::io tecm::core)
target_include_directories(pri_normalize_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(pri_normalize_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

# The same for the OBJ importer (tests/fuzz/obj_import_fuzz.cpp), its seeds
# in tests/fuzz/obj_corpus (the first byte of each picks the options).
if(TECM_LIBFUZZER)
  add_executable(obj_import_fuzz fuzz/obj_import_fuzz.cpp)
  target_link_options(obj_import_fuzz PRIVATE -fsanitize=fuzzer)
else()
  add_executable(obj_import_fuzz fuzz/obj_import_fuzz.cpp fuzz/driver.cpp)
  add_test(NAME fuzz.obj_import_corpus COMMAND obj_import_fuzz ${PROJECT_SOURCE_DIR}/tests/fuzz/obj_corpus)
  set_tests_properties(fuzz.obj_import_corpus PROPERTIES LABELS unit)
endif()
target_link_libraries(obj_import_fuzz PRIVATE tecm::import tecm::io tecm::core)
target_include_directories(obj_import_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(obj_import_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

# Not under the sanitizers: the consumer links the installed static layers
# without their runtime, and the module loads into a python3 without it.
if(NOT TECM_SANITIZE AND NOT TECM_LIBFUZZER)
  # tiled_ecm used by another project: installed (find_package, pkg-config) and
  # through add_subdirectory with TECM_IO_ONLY (tests/consumer/).
  add_test(NAME consumer_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/consumer_test.py)
  set_tests_properties(consumer_test PROPERTIES LABELS cli TIMEOUT 900 ENVIRONMENT
                       "TECM_BINARY_DIR=${PROJECT_BINARY_DIR};TECM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

  # The Python module (python/): against hand-worked answers and the CLI.
  add_test(NAME python_module_test COMMAND ${TECM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/python_module_test.py)
  set_tests_properties(python_module_test PROPERTIES LABELS cli ENVIRONMENT
    "TECM_BINARY=$<TARGET_FILE:tiled_ecm>;TECM_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONPATH=$<TARGET_FILE_DIR:tiled_ecm_python>")
  add_dependencies(cli_test tiled_ecm_python)
endif()
