# The core: types shared by every stage (geometry, Scene, Status, the integer
# grid, the diagram vocabulary), the geometry kernel (kernel/), normalization
# and the medial axis.  It includes nothing from backends/, tiler/ or merge/.
add_library(tecm_core STATIC
  diagram.cpp
  geometry.cpp
  grid.cpp
  kernel/bisector.cpp
  kernel/free_sides.cpp
  kernel/node_geometry.cpp
  medial_axis.cpp
  memory.cpp
  normalize.cpp
  normalize_steps.cpp
  point_location.cpp
  scene.cpp
  sites.cpp
  region.cpp
  snap_round.cpp
  status.cpp
  tile_part.cpp)
add_library(tecm::core ALIAS tecm_core)
target_include_directories(tecm_core PUBLIC $<BUILD_INTERFACE:${TECM_INCLUDE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tecm_core PUBLIC cxx_std_20)
target_include_directories(tecm_core PRIVATE ${TECM_MPFR_INCLUDE})
# MPFR (and its GMP) for the rounding step's last resort (kernel/multiprecision.h).
target_link_libraries(tecm_core PUBLIC fmt::fmt ${TECM_MPFR_LIBRARY} ${TECM_GMP_LIBRARY} PRIVATE Boost::headers TBB::tbb)
