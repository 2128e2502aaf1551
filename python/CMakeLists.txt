# The Python module `tiled_ecm` (pybind11, Debian's pybind11-dev): queries on
# a built file with numpy arrays.  build/python/tiled_ecm*.so; it links the
# shared tiled_ecm::io, so it needs nothing else at run time.
# The query library's sources again, built position-independent into the module.
get_target_property(query_sources tecm_query SOURCES)
list(TRANSFORM query_sources PREPEND ${PROJECT_SOURCE_DIR}/query/)
pybind11_add_module(tiled_ecm_python NO_EXTRAS module.cpp ${query_sources})
set_target_properties(tiled_ecm_python PROPERTIES OUTPUT_NAME tiled_ecm
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(tiled_ecm_python PRIVATE tiled_ecm_io)
