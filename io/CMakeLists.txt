# File formats: the .pri scene reader and writer, atomic output files.
add_library(tecm_io STATIC
  atomic_file.cpp
  pri_reader.cpp
  pri_writer.cpp)
add_library(tecm::io ALIAS tecm_io)
target_link_libraries(tecm_io PUBLIC tecm::core)
