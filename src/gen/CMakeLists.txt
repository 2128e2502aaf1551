# The deterministic scene generator behind `tiled_ecm gen`.
add_library(tecm_gen STATIC
  city.cpp
  families_basic.cpp
  generator.cpp
  overlap.cpp
  random_polygon.cpp)
add_library(tecm::gen ALIAS tecm_gen)
target_link_libraries(tecm_gen PUBLIC tecm::core)
