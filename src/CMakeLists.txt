# Core types shared by every stage: geometry, Scene, Status, the integer grid.
add_library(tecm_core STATIC
  geometry.cpp
  grid.cpp
  bisector.cpp
  free_sides.cpp
  medial_axis.cpp
  memory.cpp
  node_geometry.cpp
  normalize.cpp
  scene.cpp
  region.cpp
  snap_round.cpp
  status.cpp)
add_library(tecm::core ALIAS tecm_core)
target_include_directories(tecm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tecm_core PUBLIC tecm::options PRIVATE Boost::headers TBB::tbb)
