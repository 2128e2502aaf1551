# The command line (build/tiled_ecm), as a library that tiled_ecm_mpi (mpi/)
# runs too.
add_library(tecm_cli STATIC
  cmd_batch.cpp
  cmd_build.cpp
  cmd_check.cpp
  cmd_gen.cpp
  cmd_import.cpp
  cmd_path.cpp
  cmd_render.cpp
  main.cpp
  scene_options.cpp)
target_link_libraries(tecm_cli PUBLIC tecm::pipeline tecm::backends tecm::check tecm::h5 tecm::io tecm::gen tecm::render
  tecm::query tecm::import tecm::core TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(tiled_ecm tiled_ecm.cpp)
target_link_libraries(tiled_ecm PRIVATE tecm_cli)
