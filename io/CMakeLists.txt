# tiled_ecm::io, the library other programs use to read and write .ecm.h5
# files (both formats): a shared library of its own, with the part of the core
# it needs (geometry, sites, the ECM and form_ecm, tile parts).  HDF5, fmt,
# oneTBB and MPFR are private to it, so a program that links it needs nothing
# else.
add_library(tiled_ecm_io SHARED
  atomic_file.cpp
  ecm_edges.cpp
  ecm_h5.cpp
  ecm_tiles.cpp
  ../src/geometry.cpp
  ../src/grid.cpp
  ../src/kernel/bisector.cpp
  ../src/kernel/free_sides.cpp
  ../src/kernel/node_geometry.cpp
  ../src/medial_axis.cpp
  ../src/memory.cpp
  ../src/sites.cpp
  ../src/status.cpp
  ../src/tile_part.cpp)
add_library(tiled_ecm::io ALIAS tiled_ecm_io)
set_target_properties(tiled_ecm_io PROPERTIES EXPORT_NAME io VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(tiled_ecm_io PUBLIC $<BUILD_INTERFACE:${TECM_INCLUDE_DIR}>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tiled_ecm_io PUBLIC cxx_std_20)
target_include_directories(tiled_ecm_io PRIVATE ${TECM_MPFR_INCLUDE})
target_link_libraries(tiled_ecm_io PRIVATE $<BUILD_INTERFACE:HDF5::HDF5> $<BUILD_INTERFACE:fmt::fmt>
                                           $<BUILD_INTERFACE:TBB::tbb> $<BUILD_INTERFACE:${TECM_MPFR_LIBRARY}>
                                           $<BUILD_INTERFACE:${TECM_GMP_LIBRARY}>)
# Every symbol it uses is defined in it or in a library it links (not under
# the sanitizers: clang links their runtime into executables only).
if(NOT TECM_SANITIZE AND NOT TECM_LIBFUZZER)
  target_link_options(tiled_ecm_io PRIVATE -Wl,--no-undefined)
endif()
if(TECM_IO_ONLY)
  return()
endif()

# The product's own static layers: the .pri scene reader and writer, atomic
# output files.
add_library(tecm_io STATIC
  atomic_file.cpp
  pri_reader.cpp
  pri_writer.cpp)
add_library(tecm::io ALIAS tecm_io)
target_link_libraries(tecm_io PUBLIC tecm::core)

# The .ecm.h5 writer and reader (HDF5 stays inside this library).
add_library(tecm_h5 STATIC ecm_edges.cpp ecm_h5.cpp ecm_tiles.cpp)
add_library(tecm::h5 ALIAS tecm_h5)
# Installed, it links libhdf5 by its path: FindHDF5 would need the consumer
# to enable C.
target_link_libraries(tecm_h5 PUBLIC tecm::io tecm::core
                      PRIVATE $<BUILD_INTERFACE:HDF5::HDF5> $<INSTALL_INTERFACE:${HDF5_C_LIBRARY_hdf5}>)
