# Seam points and the divide-and-conquer merge of tiles (DESIGN.md §3).
add_library(tecm_merge STATIC merge.cpp portals.cpp)
add_library(tecm::merge ALIAS tecm_merge)
target_link_libraries(tecm_merge PUBLIC tecm::tiler tecm::core PRIVATE TBB::tbb)
