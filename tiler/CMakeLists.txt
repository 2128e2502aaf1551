# Tiles, windows and the site index come with the tiled build (issue 4); for
# now the Embree inside-obstacle index (DESIGN.md §5).
add_library(tecm_tiler STATIC inside_index.cpp)
add_library(tecm::tiler ALIAS tecm_tiler)
target_link_libraries(tecm_tiler PUBLIC tecm::core PRIVATE embree)
