# Queries on a built ECM: nearest obstacle point, retraction, routes for a
# disk (DESIGN.md §11).  It needs the .ecm.h5 reader alone.
add_library(tecm_query STATIC ecm_query.cpp obstacles.cpp shortest_path.cpp tiled_query.cpp)
add_library(tecm::query ALIAS tecm_query)
target_link_libraries(tecm_query PUBLIC tecm::h5 tecm::core)
