# `cmake --install build --prefix P` installs the binary, the libraries, their
# headers under P/include/tiled_ecm/, a CMake package and a pkg-config file:
#
#   find_package(tiled_ecm CONFIG REQUIRED)               # or COMPONENTS io / core
#   target_link_libraries(app PRIVATE tiled_ecm::io)      # read and write .ecm.h5
#   target_link_libraries(app PRIVATE tiled_ecm::core)    # the build as a library
#
#   c++ -std=c++20 app.cpp $(pkg-config --cflags --libs tiled_ecm-io)
#
# tiled_ecm::io is a shared library that needs nothing at configure time.
# tiled_ecm::core is the static layers of the build; the package finds their
# dependencies (Boost, oneTBB, CGAL, Embree, HDF5, EGL, fmt) when it is asked for.
include(CMakePackageConfigHelpers)
set(TECM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tiled_ecm)
set(tecm_headers ${CMAKE_INSTALL_INCLUDEDIR}/tiled_ecm)

# The headers tiled_ecm::io needs: io/ and the core's (src/, src/kernel/).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/io/ DESTINATION ${tecm_headers}/io FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/ DESTINATION ${tecm_headers}/src FILES_MATCHING PATTERN "*.h"
        PATTERN "cli" EXCLUDE PATTERN "check" EXCLUDE PATTERN "render" EXCLUDE PATTERN "gen" EXCLUDE
        PATTERN "pipeline" EXCLUDE)

install(TARGETS tiled_ecm_io EXPORT tiled_ecm_io_targets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT io
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tiled_ecm_io_targets NAMESPACE tiled_ecm:: FILE tiled_ecm-io-targets.cmake
        DESTINATION ${TECM_CMAKE_DIR})

if(NOT TECM_IO_ONLY)
  # The build as a library: the pipeline and every layer under it.
  add_library(tiled_ecm_core INTERFACE)
  add_library(tiled_ecm::core ALIAS tiled_ecm_core)
  set_target_properties(tiled_ecm_core PROPERTIES EXPORT_NAME core)
  set(tecm_core_layers tecm_core tecm_io tecm_h5 tecm_backends tecm_backend_cgal tecm_tiler tecm_merge
      tecm_pipeline tecm_query)
  target_link_libraries(tiled_ecm_core INTERFACE ${tecm_core_layers})
  foreach(lib ${tecm_core_layers})
    string(REPLACE "tecm_" "tiled_ecm_layer_" out ${lib})
    set_target_properties(${lib} PROPERTIES OUTPUT_NAME ${out} EXPORT_NAME ${out})
  endforeach()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/pipeline/ DESTINATION ${tecm_headers}/src/pipeline
          FILES_MATCHING PATTERN "*.h")
  foreach(dir backends tiler merge query)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${tecm_headers}/${dir} FILES_MATCHING PATTERN "*.h")
  endforeach()
  install(TARGETS tiled_ecm_core ${tecm_core_layers} EXPORT tiled_ecm_core_targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT core)
  install(EXPORT tiled_ecm_core_targets NAMESPACE tiled_ecm:: FILE tiled_ecm-core-targets.cmake
          DESTINATION ${TECM_CMAKE_DIR})
  install(TARGETS tiled_ecm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(TARGET tiled_ecm_mpi)  # where MPI was found (mpi/)
    install(TARGETS tiled_ecm_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  # GIS input: the GDAL module the binary loads on first use (import/CMakeLists.txt).
  install(TARGETS tiled_ecm_ogr LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/tiled_ecm)
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tiled_ecmConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/tiled_ecmConfig.cmake INSTALL_DESTINATION ${TECM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tiled_ecmConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tiled_ecmConfig.cmake ${PROJECT_BINARY_DIR}/tiled_ecmConfigVersion.cmake
        DESTINATION ${TECM_CMAKE_DIR})

# pkg-config, for the reader; relocatable (paths from the .pc file's own place).
file(RELATIVE_PATH TECM_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
string(REGEX REPLACE "/$" "" TECM_PC_TO_PREFIX "${TECM_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/tiled_ecm-io.pc.in ${PROJECT_BINARY_DIR}/tiled_ecm-io.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tiled_ecm-io.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
