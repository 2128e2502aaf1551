# Every dependency of the design, each from a Debian 12 package.  Nothing is
# downloaded at build time.  A missing one stops configuration with the name of
# the package that provides it (scripts/run.sh and scripts/test.sh install all).

set(TECM_DEBIAN_PACKAGES
    libboost-dev libcgal-dev libgmp-dev libmpfr-dev libtbb-dev libembree-dev libhdf5-dev
    hdf5-tools libegl-dev libgl-dev libegl1-mesa-dev libgl1-mesa-dri libgtest-dev libgmock-dev
    libbenchmark-dev libcli11-dev libfmt-dev nlohmann-json3-dev libcairo2-dev python3-h5py python3-matplotlib
    pkg-config pybind11-dev python3-dev libgdal-dev gdal-bin libxxhash-dev)

function(tecm_missing what package)
  message(FATAL_ERROR
    "tiled_ecm: ${what} was not found.  Install the Debian package '${package}':\n"
    "    apt-get install ${package}\n"
    "(./scripts/test.sh and ./scripts/run.sh install every needed package.)")
endfunction()

# tiled_ecm::io (the whole of a TECM_IO_ONLY build) needs these five: the
# node solver's last resort is MPFR (src/kernel/multiprecision.h).
find_package(HDF5 QUIET COMPONENTS C)
if(NOT HDF5_FOUND)
  tecm_missing("HDF5 (C library)" libhdf5-dev)
endif()
# Messages are built with fmt.
find_package(fmt 9 CONFIG QUIET)
if(NOT fmt_FOUND)
  tecm_missing("fmt" libfmt-dev)
endif()
find_package(TBB CONFIG QUIET)
if(NOT TBB_FOUND)
  tecm_missing("oneTBB" libtbb-dev)
endif()
find_path(TECM_GMP_INCLUDE gmp.h)
find_library(TECM_GMP_LIBRARY gmp)
find_library(TECM_GMPXX_LIBRARY gmpxx)
if(NOT TECM_GMP_INCLUDE OR NOT TECM_GMP_LIBRARY OR NOT TECM_GMPXX_LIBRARY)
  tecm_missing("GMP" libgmp-dev)
endif()
find_path(TECM_MPFR_INCLUDE mpfr.h)
find_library(TECM_MPFR_LIBRARY mpfr)
if(NOT TECM_MPFR_INCLUDE OR NOT TECM_MPFR_LIBRARY)
  tecm_missing("MPFR" libmpfr-dev)
endif()
if(TECM_IO_ONLY)
  return()
endif()

find_package(Boost 1.74 CONFIG QUIET)
if(NOT Boost_FOUND)
  tecm_missing("Boost (headers, Boost.Polygon)" libboost-dev)
endif()
find_path(TECM_BOOST_POLYGON_VORONOI boost/polygon/voronoi.hpp HINTS ${Boost_INCLUDE_DIRS})
if(NOT TECM_BOOST_POLYGON_VORONOI)
  tecm_missing("boost/polygon/voronoi.hpp" libboost-dev)
endif()

set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 CONFIG QUIET)
if(NOT CGAL_FOUND)
  tecm_missing("CGAL" libcgal-dev)
endif()

find_package(embree 3 CONFIG QUIET)
if(NOT embree_FOUND)
  tecm_missing("Embree 3" libembree-dev)
endif()

find_program(TECM_H5DUMP h5dump)
if(NOT TECM_H5DUMP)
  tecm_missing("h5dump" hdf5-tools)
endif()

set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
if(NOT OpenGL_OpenGL_FOUND)
  tecm_missing("OpenGL (libglvnd)" libgl-dev)
endif()
if(NOT OpenGL_EGL_FOUND)
  tecm_missing("EGL (libglvnd)" libegl-dev)
endif()
find_path(TECM_MESA_EGL_HEADER EGL/eglmesaext.h)
if(NOT TECM_MESA_EGL_HEADER)
  tecm_missing("Mesa's EGL headers" libegl1-mesa-dev)
endif()
find_file(TECM_MESA_SWRAST swrast_dri.so PATH_SUFFIXES dri
          PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib)
if(NOT TECM_MESA_SWRAST)
  tecm_missing("Mesa's software renderer (swrast_dri.so)" libgl1-mesa-dri)
endif()

find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  tecm_missing("CLI11" libcli11-dev)
endif()
# --stats is written with nlohmann's JSON (ordered keys), header only.
find_package(nlohmann_json 3.11 CONFIG QUIET)
if(NOT nlohmann_json_FOUND)
  tecm_missing("nlohmann-json" nlohmann-json3-dev)
endif()

# The importers (import/): GIS vector data through GDAL/OGR, and XXH3 for
# the scene hashes the batch command compares.
find_package(GDAL 3 QUIET)
if(NOT GDAL_FOUND)
  tecm_missing("GDAL" libgdal-dev)
endif()
find_path(TECM_XXHASH_INCLUDE_DIR xxhash.h)
find_library(TECM_XXHASH_LIBRARY xxhash)
if(NOT TECM_XXHASH_INCLUDE_DIR OR NOT TECM_XXHASH_LIBRARY)
  tecm_missing("xxHash" libxxhash-dev)
endif()

find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  tecm_missing("pkg-config" pkg-config)
endif()
pkg_check_modules(CAIRO QUIET IMPORTED_TARGET cairo)
if(NOT CAIRO_FOUND)
  tecm_missing("Cairo" libcairo2-dev)
endif()

if(TECM_BUILD_TESTS)
  find_package(GTest CONFIG QUIET)
  if(NOT GTest_FOUND)
    tecm_missing("GoogleTest" libgtest-dev)
  endif()
  if(NOT TARGET GTest::gmock)
    tecm_missing("GoogleMock" libgmock-dev)
  endif()
endif()
if(TECM_BUILD_BENCHMARKS OR TECM_BUILD_TESTS)
  find_package(benchmark CONFIG QUIET)
  if(NOT benchmark_FOUND)
    tecm_missing("Google Benchmark" libbenchmark-dev)
  endif()
endif()

# Debian's own Python (not a pyenv one on PATH): it has h5py and matplotlib.
find_program(TECM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TECM_PYTHON3)
  tecm_missing("Debian's python3" python3)
endif()
foreach(mod_pkg "h5py;python3-h5py" "matplotlib;python3-matplotlib")
  list(GET mod_pkg 0 mod)
  list(GET mod_pkg 1 pkg)
  execute_process(COMMAND ${TECM_PYTHON3} -c "import ${mod}" RESULT_VARIABLE rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    tecm_missing("Python module ${mod}" ${pkg})
  endif()
endforeach()

# The Python module (python/): pybind11 against Debian's python3.
set(PYTHON_EXECUTABLE ${TECM_PYTHON3} CACHE FILEPATH "The python3 the module is built for" FORCE)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  tecm_missing("pybind11" pybind11-dev)
endif()
