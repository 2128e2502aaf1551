# `tiled_ecm render`: a .ecm.h5 file drawn with Cairo (Cairo stays in this library).
add_library(tecm_render STATIC render.cpp)
add_library(tecm::render ALIAS tecm_render)
target_link_libraries(tecm_render PUBLIC tecm::core PRIVATE tecm::h5 tecm::io PkgConfig::CAIRO)
