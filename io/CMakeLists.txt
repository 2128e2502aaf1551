# File formats: the .pri scene reader and writer, atomic output files.
add_library(tecm_io STATIC
  atomic_file.cpp
  pri_reader.cpp
  pri_writer.cpp)
add_library(tecm::io ALIAS tecm_io)
target_link_libraries(tecm_io PUBLIC tecm::core)

# The .ecm.h5 writer and reader (HDF5 stays inside this library).
add_library(tecm_h5 STATIC ecm_h5.cpp ecm_tiles.cpp)
add_library(tecm::h5 ALIAS tecm_h5)
target_link_libraries(tecm_h5 PUBLIC tecm::io tecm::core PRIVATE HDF5::HDF5)
