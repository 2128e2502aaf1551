# Scenes from the formats levels and maps come in (import/scene_input.h):
# .pri, OBJ meshes, and GIS vector data through GDAL/OGR; and the XXH3 hash
# of a scene's bytes that the batch command compares.
#
# GDAL lives in a module of its own, libtiled_ecm_ogr.so, loaded the first
# time a GIS file is read: linked into the binary, its hundred libraries
# would cost every start of tiled_ecm about 80 ms.
add_library(tiled_ecm_ogr MODULE ogr_reader.cpp ../src/status.cpp)
target_include_directories(tiled_ecm_ogr PRIVATE ${TECM_INCLUDE_DIR})
target_compile_features(tiled_ecm_ogr PRIVATE cxx_std_20)
target_link_libraries(tiled_ecm_ogr PRIVATE GDAL::GDAL fmt::fmt)
set_target_properties(tiled_ecm_ogr PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_library(tecm_import STATIC free_region.cpp obj_reader.cpp ogr_import.cpp scene_input.cpp)
add_library(tecm::import ALIAS tecm_import)
target_link_libraries(tecm_import PUBLIC tecm::io tecm::core PRIVATE ${TECM_XXHASH_LIBRARY} fmt::fmt ${CMAKE_DL_LIBS})
target_include_directories(tecm_import PRIVATE ${TECM_XXHASH_INCLUDE_DIR})
target_compile_definitions(tecm_import PRIVATE
  TECM_OGR_MODULE_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  TECM_OGR_MODULE_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/tiled_ecm/libtiled_ecm_ogr.so"
  TECM_OGR_MODULE_BUILT="$<TARGET_FILE:tiled_ecm_ogr>")
add_dependencies(tecm_import tiled_ecm_ogr)
