# Tiles, windows, the site index, the finality rule and the adaptive halo
# (tile_build), and the Embree inside-obstacle index (DESIGN.md §5).
add_library(tecm_tiler STATIC auto_tile.cpp finality.cpp inside_index.cpp site_index.cpp tile_build.cpp)
add_library(tecm::tiler ALIAS tecm_tiler)
target_link_libraries(tecm_tiler PUBLIC tecm::backends tecm::core PRIVATE embree)
